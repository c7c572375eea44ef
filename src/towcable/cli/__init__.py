"""The ``towcable`` command: thin glue over the API.

Every failure the user can cause prints one line (``error: ...``) on stderr and exits
non-zero: 2 for bad input, 1 for a run that failed numerically.  No traceback.

``common`` holds the app and its shared glue; one module per group of commands: ``run``
(params, equilibrium, simulate), ``matching`` (reproduce, calibrate), ``control``, ``plan``,
``gusts``, ``fidelity``, ``orbits``, ``sweep``, ``data`` (export); ``__main__`` runs it.
"""

from __future__ import annotations

from towcable.cli import (  # noqa: F401
    control,
    data,
    fidelity,
    gusts,
    matching,
    orbits,
    plan,
    run,
    sweep,
)
from towcable.cli.common import app, err

__all__ = ["app", "main"]


def main() -> None:
    """Console-script entry point: usage errors too are one line (``error: ...``).

    Typer vendors its own click, so its exceptions are recognised by click's interface
    (``format_message``, ``exit_code``) rather than by class.
    """
    try:
        code = app(standalone_mode=False)
    except SystemExit:
        raise
    except Exception as exc:
        kind = type(exc).__name__
        if kind == "NoArgsIsHelpError":
            raise SystemExit(0) from None  # the help was shown
        if kind == "Abort":
            err.print("error: interrupted; nothing was written", markup=False)
            raise SystemExit(130) from None
        if hasattr(exc, "format_message") and hasattr(exc, "exit_code"):
            ctx = getattr(exc, "ctx", None)
            hint = f" (see {ctx.command_path} --help)" if ctx is not None else ""
            # typer words a bad choice "Value error, 'x' is not one of ...": the value says it
            message = exc.format_message().replace("Value error, ", "")
            err.print(f"error: {message}{hint}", markup=False, highlight=False, soft_wrap=True)
            raise SystemExit(int(exc.exit_code)) from None
        err.print(f"error: internal error ({kind}: {exc}); please report it", markup=False)
        raise SystemExit(3) from None
    raise SystemExit(code if isinstance(code, int) else 0)


if __name__ == "__main__":  # pragma: no cover
    main()

