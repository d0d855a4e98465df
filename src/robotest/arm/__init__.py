"""Arm control: kinematics, operations -> motions, safety envelope, drivers, firmware emulators."""
