"""``python -m towcable.cli``: the same as the ``towcable`` command."""

from towcable.cli import main

main()
