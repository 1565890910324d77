"""The ``aibo-nav`` console script of the package: the Rust command line in this process."""

from __future__ import annotations

import sys

from . import _core


def main() -> None:
    """``aibo-nav ARGS`` (as the Rust binary; ``aibo-nav --help`` lists the commands)."""
    sys.exit(_core.cli(sys.argv[1:]))


if __name__ == "__main__":
    main()
