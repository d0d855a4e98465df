"""Re-issuing a recorded session on another device, and cross-session diff."""
