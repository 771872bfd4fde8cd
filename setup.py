"""Package list for setuptools (everything else is in pyproject.toml).

pyproject.toml cannot combine automatic package discovery with an extra package mapped from
another folder, so the list is built here: every ``smc_mm*`` package below ``smc_mm/``, plus
``smc_mm.urdf``, which ``[tool.setuptools.package-dir]`` maps to the top-level ``urdf/`` folder.
"""

from setuptools import find_namespace_packages, setup

setup(packages=[*find_namespace_packages(include=["smc_mm*"]), "smc_mm.urdf"])
