"""MkDocs hook: put live ``selfmotion`` help texts and outputs into the pages.

* A page line ``<!-- selfmotion-help: trace -->`` becomes the help of
  ``selfmotion trace`` in a code block (``<!-- selfmotion-help -->``: the help
  of ``selfmotion`` itself), taken from the installed parser at build time.
* A page line ``<!-- selfmotion-run: kinetics --robot planar3 --q 0.3 -1.2 1.5 -->``
  becomes the command and what it prints, run in-process at build time (keep
  these to fast commands that write no files).

So the command-line reference cannot drift from the code. Every registered
sub-command must have its help placeholder somewhere; a missing one, an
unknown command, or a command that fails is a warning, which fails
``mkdocs build --strict``.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import logging
import os
import re
import shlex
from typing import Any

# Under "mkdocs." so that the strict build counts these warnings.
log = logging.getLogger("mkdocs.plugins.selfmotion_cli_help")

PLACEHOLDER = re.compile(r"^<!-- selfmotion-help(?::\s*(?P<command>[\w-]+))?\s*-->$", re.MULTILINE)
RUN = re.compile(r"^<!-- selfmotion-run:\s*(?P<argv>.+?)\s*-->$", re.MULTILINE)
#: Width of the help text (argparse reads COLUMNS).
COLUMNS = "96"

_documented: set[str] = set()


def _parser() -> tuple[argparse.ArgumentParser, dict[str, argparse.ArgumentParser]]:
    from selfmotion.cli import build_parser

    parser = build_parser()
    commands: dict[str, argparse.ArgumentParser] = {}
    for action in parser._actions:  # argparse keeps sub-parsers in a private action
        if isinstance(action, argparse._SubParsersAction):
            commands.update(action.choices)
    return parser, commands


def _help(parser: argparse.ArgumentParser) -> str:
    saved = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = COLUMNS
    try:
        return parser.format_help().rstrip()
    finally:
        if saved is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = saved


def on_pre_build(config: Any, **kwargs: Any) -> None:
    _documented.clear()


def _run(argv: list[str]) -> tuple[int, str]:
    from selfmotion.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(argv)
    return status, out.getvalue() + err.getvalue()


def on_page_markdown(markdown: str, page: Any, config: Any, files: Any, **kwargs: Any) -> str:
    if "<!-- selfmotion-run:" in markdown:
        markdown = RUN.sub(lambda match: _output(match, page), markdown)
    if "<!-- selfmotion-help" not in markdown:
        return markdown
    main, commands = _parser()

    def replace(match: re.Match[str]) -> str:
        name = match["command"]
        if name is None:
            text, command = _help(main), "selfmotion --help"
        elif name in commands:
            _documented.add(name)
            text, command = _help(commands[name]), f"selfmotion {name} --help"
        else:
            log.warning("%s: no sub-command %r (known: %s)", page.file.src_path, name, ", ".join(commands))
            return match.group(0)
        return f"```console\n$ {command}\n{text}\n```"

    return PLACEHOLDER.sub(replace, markdown)


def _output(match: re.Match[str], page: Any) -> str:
    argv = shlex.split(match["argv"])
    status, text = _run(argv)
    if status != 0:
        log.warning("%s: `selfmotion %s` exited with status %s: %s", page.file.src_path, match["argv"], status, text)
    lines = "\n".join(line.rstrip() for line in text.rstrip().splitlines())
    return f"```console\n$ selfmotion {match['argv']}\n{lines}\n```"


def on_env(env: Any, config: Any, files: Any, **kwargs: Any) -> Any:
    _, commands = _parser()
    missing = sorted(set(commands) - _documented)
    if missing:
        log.warning("sub-commands without a <!-- selfmotion-help: NAME --> section in the docs: %s", ", ".join(missing))
    return env
