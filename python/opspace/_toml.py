"""A small TOML writer for scenarios built in Python (tables of numbers, texts, booleans and lists).

Only what scenario and study files use: nested tables (dicts), strings, booleans, ints,
floats (finite, written with repr so they read back to the same double) and lists of them.
"""
import math
from typing import Any, Dict, List


def _value(v: Any, where: str) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"{where}: {v} is not a finite number")
        return repr(v)
    if isinstance(v, str):
        escaped = v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
        return f'"{escaped}"'
    if hasattr(v, "tolist"):  # numpy arrays and scalars
        return _value(v.tolist(), where)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x, f"{where}[{i}]") for i, x in enumerate(v)) + "]"
    raise ValueError(f"{where}: cannot write a {type(v).__name__} to TOML")


def dumps(doc: Dict[str, Any]) -> str:
    """The TOML text of a dict of tables."""
    lines: List[str] = []

    def table(name: str, body: Dict[str, Any]) -> None:
        scalars = {k: v for k, v in body.items() if not isinstance(v, dict)}
        subtables = {k: v for k, v in body.items() if isinstance(v, dict)}
        if name:
            lines.append(f"[{name}]")
        for k, v in scalars.items():
            lines.append(f"{k} = {_value(v, f'{name}.{k}' if name else k)}")
        if name or scalars:
            lines.append("")
        for k, v in subtables.items():
            table(f"{name}.{k}" if name else k, v)

    if not isinstance(doc, dict):
        raise ValueError("a scenario or spec must be a dict of tables")
    table("", doc)
    return "\n".join(lines)
