#!/usr/bin/env python3
"""Print docs/scenario-keys.md, the scenario keys with their defaults and meanings, from the
dataclasses (abs_hil/generated_docs.py, which `make keys` runs to write the page)."""

from abs_hil.generated_docs import scenario_keys_md

if __name__ == "__main__":
    print(scenario_keys_md(), end="")
