"""Robots shipped with vdcpin: URDFs and their elasticity sidecars (installed as data)."""
