"""``robotest eval``: the paper's Table 1 and case-study timing, reproduced on the simulated rig."""
