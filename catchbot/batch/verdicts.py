"""The verdict names a batch itself gives, and what counts as a catch: shared by the results
store, the studies (catchbot.region) and the figures (catchbot.plots), which import it from
here (no study imports another's figures' module, nor the figures a study)."""

CAUGHT = "caught"
INVALID = "invalid_throw"  # the verdict of a throw that is not simulated (see Throw.validate)
ERROR = "error"  # the verdict of a throw whose simulation raised


def is_caught(row: dict) -> bool:
    """Whether a row (region.csv, results.csv or docs/region*'s verdicts.csv) is a catch: by its
    verdict, which every one of those tables has."""
    return row.get("verdict") == CAUGHT
