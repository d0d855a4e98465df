"""The simulated rig: device profiles, app engine and bundled apps, camera model, scene, arm."""
