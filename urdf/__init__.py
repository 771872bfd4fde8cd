"""Robot descriptions shipped with smc_mm (installed as the package ``smc_mm.urdf``)."""
