"""Collections of sessions: manifest, generation, parallel analysis."""
