"""Command-line programs of vdcpin (installed as ``vdcpin.apps``)."""
