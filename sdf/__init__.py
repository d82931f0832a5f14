"""catchbot's models (SDFormat, and the YAML written with them by tools/models/make_models.py),
installed as the package data of ``catchbot.models`` (pyproject.toml maps that package to this
folder), so that ``pip install`` alone, without a checkout, gives a worker the models."""
