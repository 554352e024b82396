"""gaitsim's command line (installed as the package ``gaitsim_cli``); a thin layer over ``gaitsim``."""
