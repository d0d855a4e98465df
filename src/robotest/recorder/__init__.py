"""The live loop: observe, perceive, decide, act, wait for the screen to settle."""
