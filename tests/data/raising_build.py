"""A case file whose build() raises (a test of the one-line report)."""

from dataclasses import dataclass


@dataclass(frozen=True)
class Params:
    pass


def build(p):
    return {"dx": 0.1}["dy"]
