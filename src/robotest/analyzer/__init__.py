"""Offline analysis of session logs: re-perception, bug finding, metrics, reports, Rerun export."""
