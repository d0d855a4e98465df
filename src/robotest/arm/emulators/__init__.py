"""Firmware emulators on pseudo-terminals: the uArm, DexArm and Dobot protocols, spoken by a simulated arm.

Each emulator opens a pty pair, serves the controller's protocol on the master side from a thread
and prints nothing: its ``port`` (the slave's path) is what a driver or a third-party client opens.
Reachability uses the real kinematics (an unreachable target is refused the way the firmware
refuses it) and motions take their modelled time, scaled by ``time_scale``.
"""
