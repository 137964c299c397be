"""`python -m abs_hil` and the `abs-hil` command."""

import sys

from abs_hil import lazy_asammdf


def main() -> int:
    lazy_asammdf.defer()        # before the first `import can`: only MF4 needs asammdf
    from abs_hil.cli import main as cli_main
    return cli_main()


if __name__ == "__main__":
    sys.exit(main())
