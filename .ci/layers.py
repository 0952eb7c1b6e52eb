#!/usr/bin/env python3
"""Fails when the library's modules depend on each other in a cycle.

Each file of src/ (the binary's src/bin/ left out) is a module. Module A
depends on module B when A's code (its tests left out) names a path into B:
`use crate::b::…`, `crate::b::f()`, `super::…`, braces expanded, and a path
through a re-export (`pub use`) counts as one into the module the item comes
from (`super::Renderer` in `render::gpu` is a use of `render::renderer`). A child may
use its ancestors' items and a parent its children's (that is what a folder
means); any other dependency is one between the two siblings that hold A and
B under their nearest common ancestor (`check::numeric` using
`shader::exact_method` is `check` using `shader`), and those must point one
way, so that the stages, and the parts of each, read top to bottom. A cycle
is printed with a line that makes each of its edges.
"""
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent / "src"
IDENT = r"[A-Za-z_][A-Za-z0-9_]*"


def module_of(path):
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts in (["lib"], ["main"]):
        return ()
    if parts[-1] == "mod":
        parts.pop()
    return tuple(parts)


def without_tests(text):
    """The file's code up to its unit tests (`#[cfg(test)] mod … {`), its
    comments and string literals blanked: a doc link or a message that says
    `use` names no dependency."""
    text = re.sub(r'"(?:\\.|[^"\\])*"', '""', text)
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    text = re.sub(r"//[^\n]*", "", text)
    match = re.search(r"#\[cfg\(test\)\]\s*(pub(\(crate\))?\s+)?mod\s+\w+\s*\{", text)
    return text[: match.start()] if match else text


def test_modules(modules):
    """The modules declared `#[cfg(test)] mod name;`: test code in files."""
    out = set()
    for module, (_, text) in modules.items():
        for m in re.finditer(r"#\[cfg\(test\)\]\s*mod\s+(\w+)\s*;", text):
            out.add(module + (m.group(1),))
    return out


def reexports(modules):
    """What each module re-exports (`pub use …`): (module, name) → the
    absolute path of the item, so that a path through a parent's re-export
    counts as a use of the module the item comes from."""
    out = {}
    for module, (_, text) in modules.items():
        for m in re.finditer(r"\bpub(?:\([a-z]+\))?\s+use\s+([^;]+);", text):
            for segments in expand(m.group(1)):
                target = resolve(module, segments) or module + tuple(
                    s.split(" as ")[0].strip() for s in segments
                )
                name = segments[-1].split(" as ")[-1].strip()
                out[(module, name)] = target
    return out


def expand(tree):
    """`a::{b, c::{d, e}}` → [a::b, a::c::d, a::c::e] (segment lists)."""
    tree = tree.strip()
    depth, start = 0, None
    for k, ch in enumerate(tree):
        if ch == "{" and depth == 0:
            start = k
            break
    if start is None:
        return [[s for s in tree.split("::") if s]]
    prefix = [s for s in tree[:start].split("::") if s]
    inner = tree[start + 1 : tree.rindex("}")]
    items, depth, last = [], 0, 0
    for k, ch in enumerate(inner):
        if ch == "{":
            depth += 1
        elif ch == "}":
            depth -= 1
        elif ch == "," and depth == 0:
            items.append(inner[last:k])
            last = k + 1
    items.append(inner[last:])
    out = []
    for item in items:
        if item.strip():
            out += [prefix + rest for rest in expand(item)]
    return out


def resolve(module, segments):
    """The absolute path a relative one names from `module` (a file)."""
    base, k = None, 0
    if segments and segments[0] == "crate":
        base, k = (), 1
    elif segments and segments[0] in ("super", "self"):
        base = module
        while k < len(segments) and segments[k] in ("super", "self"):
            if segments[k] == "super":
                base = base[:-1]
            k += 1
    if base is None:
        return None
    return base + tuple(s.split(" as ")[0].strip() for s in segments[k:])


def main():
    modules = {}
    for path in sorted(ROOT.rglob("*.rs")):
        if "bin" in path.relative_to(ROOT).parts:
            continue
        modules[module_of(path)] = (path, without_tests(path.read_text()))
    for module in test_modules(modules):
        modules.pop(module, None)
    exported = reexports(modules)

    def defining(target):
        """The module that defines what `target` names, re-exports followed."""
        for _ in range(8):
            module = target
            while module and module not in modules:
                module = module[:-1]
            rest = target[len(module) :]
            if not rest or (module, rest[0]) not in exported:
                return module
            target = exported[(module, rest[0])] + rest[1:]
        return module

    edges = {}
    for module, (path, text) in modules.items():
        found = []
        for m in re.finditer(r"\buse\s+([^;]+);", text):
            for segments in expand(m.group(1)):
                found.append((segments, m.start()))
        for m in re.finditer(rf"\b(?:crate|super)(?:::{IDENT})+", text):
            found.append((m.group(0).split("::"), m.start()))
        for segments, at in found:
            target = resolve(module, segments)
            if target is None:
                continue
            target = defining(target)
            if target == module[: len(target)] or module == target[: len(module)]:
                continue
            # Lifted to the two children of their nearest common ancestor:
            # `check::numeric` using `shader::exact_method` is `check` using
            # `shader`, as siblings in the crate.
            common = 0
            while module[common] == target[common]:
                common += 1
            a, b = module[: common + 1], target[: common + 1]
            line = text.count("\n", 0, at) + 1
            edges.setdefault(a, {}).setdefault(b, f"{path.relative_to(ROOT.parent)}:{line}")
    # Tarjan's strongly connected components.
    index, low, stack, on, sccs = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in edges.get(v, {}):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            scc = []
            while True:
                w = stack.pop()
                on.discard(w)
                scc.append(w)
                if w == v:
                    break
            if len(scc) > 1:
                sccs.append(scc)

    sys.setrecursionlimit(10000)
    for v in list(edges):
        if v not in index:
            visit(v)
    name = lambda m: "::".join(m) or "crate"
    if not sccs:
        print(f"layers: {len(modules)} modules, {sum(map(len, edges.values()))} dependencies between siblings, no cycle")
        return 0
    for scc in sccs:
        members = set(scc)
        print("cycle: " + " ↔ ".join(sorted(map(name, scc))))
        for a in sorted(scc):
            for b, where in sorted(edges.get(a, {}).items()):
                if b in members:
                    print(f"  {name(a)} → {name(b)}  ({where})")
    return 1


if __name__ == "__main__":
    sys.exit(main())
