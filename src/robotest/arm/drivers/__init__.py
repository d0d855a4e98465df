"""Arm drivers, one module per backend, registered by name in :mod:`robotest.arm.drivers.registry`."""
