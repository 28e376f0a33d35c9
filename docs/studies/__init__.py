"""The robustness study's specs (``robustness*.yaml``, for ``vdcpin sweep``), installed with
vdcpin as ``vdcpin.studies.specs``: ``importlib.resources.files("vdcpin.studies.specs")``."""
