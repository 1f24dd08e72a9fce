"""Helpers of the scripts that write documentation."""
from pathlib import Path


def replace_block(path: Path, name: str, text: str) -> bool:
    """Replace the text between ``<!-- name:start -->`` and ``<!-- name:end -->`` in a file.

    Returns whether the markers were found (the file is left as it is otherwise).
    """
    start_tag, end_tag = f"<!-- {name}:start -->", f"<!-- {name}:end -->"
    body = path.read_text(encoding="utf-8")
    if start_tag not in body or end_tag not in body:
        return False
    head, rest = body.split(start_tag, 1)
    _, tail = rest.split(end_tag, 1)
    path.write_text(f"{head}{start_tag}\n{text}{end_tag}{tail}", encoding="utf-8")
    return True


def table3_text(table, method: str, wall: float, script: str) -> str:
    """The generated Table 3 block (docs/table3.md and the README) from ``compare_table3``."""
    from vibroopt import __version__
    from vibroopt.workflows.paper import markdown_table

    return (f"<!-- written by {script} (method {method}, vibroopt {__version__}, {wall:.0f} s); "
            f"do not edit by hand -->\n{markdown_table(table)}\n")
