"""Fail when a function of the package or its rules is above cyclomatic complexity 15 (radon's measure)."""

from __future__ import annotations

import sys
from pathlib import Path

from radon.complexity import cc_visit

LIMIT = 15
ROOTS = ("avalint", "rules")


def main() -> int:
    root = Path(__file__).resolve().parent.parent
    over = []
    for folder in ROOTS:
        for path in sorted((root / folder).rglob("*.py")):
            for block in cc_visit(path.read_text(encoding="utf-8")):
                for item in (block, *getattr(block, "closures", ())):
                    if item.complexity > LIMIT:
                        name = f"{block.classname}.{item.name}" if getattr(block, "classname", None) else item.name
                        over.append(f"{path.relative_to(root)}:{item.lineno} {name} {item.complexity}")
    for line in over:
        print(line)
    print(f"{len(over)} functions above cyclomatic complexity {LIMIT}" if over else f"no function above {LIMIT}")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
