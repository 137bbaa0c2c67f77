"""The prognostics tool's shape, as issue 13 fixed it: its modules form no import cycle, no
source file of `tools/ema-phm/src` is over 400 lines and no function there over 80. The
checks read the sources as rustfmt leaves them (scripts/test.sh runs `cargo fmt --check`), so
a function is the lines from its `fn` to the closing brace at the same indentation."""

import re
from pathlib import Path

import pytest

from conftest import REPO

SRC = REPO / "tools" / "ema-phm" / "src"
MAX_FILE_LINES = 400
MAX_FN_LINES = 80

FN_START = re.compile(r"^(?P<indent>\s*)(pub(\([^)]*\))?\s+)?(const\s+)?(async\s+)?(unsafe\s+)?fn\s+(?P<name>\w+)")
USE_CRATE = re.compile(r"\bcrate::(?P<path>[a-z_][a-z0-9_]*(::[a-z_][a-z0-9_]*)*)")


def sources():
    files = sorted(SRC.rglob("*.rs"))
    assert files, f"no Rust sources under {SRC}"
    return files


def module_of(path: Path) -> str:
    """`src/report/markdown.rs` -> `report::markdown`; `mod.rs` names its folder; the crate
    roots (`lib.rs`, `main.rs`) and the binary's `cli` folder are not modules of the library."""
    rel = path.relative_to(SRC).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "mod":
        parts.pop()
    return "::".join(parts)


def functions(text: str):
    """(name, first line, length) of every function with a body, nested ones included."""
    lines = text.splitlines()
    for i, line in enumerate(lines):
        m = FN_START.match(line)
        if not m or line.rstrip().endswith(";"):
            continue
        indent = m.group("indent")
        # a one-line body, or a signature that ends on this or a later line with `{`
        for j in range(i, len(lines)):
            if lines[j] == indent + "}" or (j == i and line.rstrip().endswith("}")):
                yield m.group("name"), i + 1, j - i + 1
                break
            if j > i and FN_START.match(lines[j]) and len(FN_START.match(lines[j]).group("indent")) <= len(indent):
                break  # a declaration without a body (a trait method): no length to judge


def test_no_file_over_the_limit():
    long = [(p.relative_to(REPO), n) for p in sources() if (n := len(p.read_text().splitlines())) > MAX_FILE_LINES]
    assert not long, f"files over {MAX_FILE_LINES} lines: {long}"


def test_no_function_over_the_limit():
    long = []
    for p in sources():
        for name, line, n in functions(p.read_text()):
            if n > MAX_FN_LINES:
                long.append(f"{p.relative_to(REPO)}:{line} {name} ({n} lines)")
    assert not long, f"functions over {MAX_FN_LINES} lines: {long}"


def test_the_function_finder_sees_long_functions():
    """The finder itself, on a made-up source: a check that found nothing because it parsed
    nothing would pass the test above for every codebase."""
    body = "\n".join(f"    let x{i} = {i};" for i in range(85))
    text = f"pub fn short() -> u8 {{ 1 }}\n\nfn long() {{\n{body}\n}}\n\nimpl A {{\n    fn m(&self) {{\n    }}\n}}\n"
    found = {name: n for name, _, n in functions(text)}
    assert found == {"short": 1, "long": 87, "m": 2}


def library_edges():
    """Module -> the top-level modules it names through `crate::` (the library's own graph;
    the binary's `cli` folder sits above the library and is left out)."""
    edges = {}
    for p in sources():
        mod = module_of(p)
        top = mod.split("::")[0]
        if top in ("lib", "main", "cli"):
            continue
        text = re.sub(r"//[^\n]*", "", p.read_text())  # doc links and comments are not imports
        for m in USE_CRATE.finditer(text):
            target = m.group("path").split("::")[0]
            if target != top:
                edges.setdefault(top, set()).add(target)
    return edges


def find_cycle(edges):
    state, stack = {}, []

    def visit(n):
        state[n] = "open"
        stack.append(n)
        for m in sorted(edges.get(n, ())):
            if state.get(m) == "open":
                return stack[stack.index(m):] + [m]
            if m not in state and (c := visit(m)):
                return c
        state[n] = "done"
        stack.pop()
        return None

    for n in sorted(edges):
        if n not in state and (c := visit(n)):
            return c
    return None


def test_no_import_cycle_between_modules():
    edges = library_edges()
    assert len(edges) >= 10, f"the import graph looks unparsed: {edges}"
    cycle = find_cycle(edges)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


@pytest.mark.parametrize(
    "edges,cyclic",
    [({"a": {"b"}, "b": {"c"}}, False), ({"a": {"b"}, "b": {"c"}, "c": {"a"}}, True), ({"a": {"a"}}, True)],
)
def test_the_cycle_finder(edges, cyclic):
    assert (find_cycle(edges) is not None) == cyclic
