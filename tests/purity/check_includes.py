#!/usr/bin/env python3
"""common/ and firmware/ must build freestanding: only these standard headers, no OS headers,
nothing that allocates, throws or needs RTTI (the architecture's purity rules). One check per
source file; a folder without sources fails (a wrong root would otherwise check nothing).

The layers (the README's table): common/ includes nothing of the project's but itself; firmware/
includes of the HAL only its contract (the concepts, LAYER_CONTRACT), never a port
implementation; the HAL's own headers (hal/include) include no firmware (a board image's runtime
and main, under hal/<board>/, may)."""
import os
import pathlib
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402

# <atomic>: freestanding, for the board's lock-free channels between its contexts (each use asserts
# is_always_lock_free, so no libatomic lock can appear).
ALLOWED_STD = {"cstdint", "cstddef", "climits", "limits", "type_traits", "array", "utility",
               "concepts", "bit", "span", "atomic"}
FORBIDDEN_CALLS = re.compile(r"\b(new|delete|malloc|free|calloc|realloc|throw|try|catch|typeid|dynamic_cast)\b")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
LAYER_CONTRACT = {"flex/hal/can_port.hpp", "flex/hal/flash.hpp"}


def layer_problem(folder, name):
    """Why a project include breaks the layers, or None."""
    if folder == "common" and not (name.startswith("flex/common/") or name.startswith("flex/protocol/") or name.startswith("flex/boot/")):
        return "common/ includes only common/"
    if folder == "firmware" and name.startswith("flex/hal/") and name not in LAYER_CONTRACT:
        return "firmware/ includes of the HAL only its contract (" + ", ".join(sorted(LAYER_CONTRACT)) + "), not a port implementation"
    if folder == "hal/include" and name.startswith("flex/firmware/"):
        return "the HAL's contract and ports (hal/include) include no firmware"
    return None

root = pathlib.Path(sys.argv[1])
c = Checks()
for folder in ("common", "firmware", "hal/include"):
    sources = [p for p in sorted((root / folder).rglob("*")) if p.suffix in (".hpp", ".cpp", ".h")]
    c.check(len(sources) > 0, f"no sources under {root / folder}")
    for path in sources:
        problems = []
        for number, line in enumerate(path.read_text().splitlines(), 1):
            code = line.split("//", 1)[0]
            match = INCLUDE.match(code)
            if match:
                kind, name = match.groups()
                if kind == "<" and name not in ALLOWED_STD:
                    problems.append(f"{path}:{number}: <{name}> is not allowed in {folder}/")
                if kind == '"' and not name.startswith("flex/"):
                    problems.append(f"{path}:{number}: \"{name}\": include project headers as flex/...")
                why = layer_problem(folder, name) if kind == '"' else None
                if why:
                    problems.append(f"{path}:{number}: \"{name}\": {why}")
            if FORBIDDEN_CALLS.search(code) and "= delete" not in code:
                problems.append(f"{path}:{number}: heap, exception or RTTI use: {code.strip()}")
        c.check(not problems, "\n      ".join(problems))
c.finish()
