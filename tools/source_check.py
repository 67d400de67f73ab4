"""What the source checks (check_layers.py, check_sizes.py) share: the tree
they read and how they end."""
import os
import sys


def source_root(argv):
    """The tree to check: the argument, or the checkout this file is in."""
    return argv[1] if len(argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def finish(problems, summary):
    """Prints every problem and exits 1, or prints the summary."""
    for p in problems:
        print(p)
    if problems:
        sys.exit(1)
    print(summary)
