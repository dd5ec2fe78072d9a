#!/usr/bin/env python3
"""Checks the workspace's module structure, in every crate under crates/ and in python/src.

1. No cycle in any crate's module graph: module a uses module b (directly, through `use` or an
   inline path `crate::b::…`/`super::b::…`) and b uses a, directly or through others. Only code
   before a file's first `#[cfg(test)]` counts; comments and doc comments do not. A module's
   use of one of its ancestors (`super::`, `crate::` items re-exported by the root) does not
   count, as the issue states.
2. No `.rs` file under crates/*/src or python/src has more than 800 lines before its
   `#[cfg(test)]` module (doc comments and blank lines count).
3. No function in those files is longer than 120 lines, from its `fn` line to its closing
   brace (tests, after the first `#[cfg(test)]`, excluded; a stage of an algorithm is a
   function of its own).

Prints every violation and exits 1 if there is one. Usage: module-graph.py [WORKSPACE_ROOT]
"""
import os
import re
import sys

LIMIT = 800
FN_LIMIT = 120


def module_of(src_root, path):
    rel = os.path.relpath(path, src_root)[:-3].split(os.sep)
    if rel[-1] in ("lib", "main", "mod"):
        rel = rel[:-1]
    return tuple(rel)


def code_before_tests(text):
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if line.strip().startswith("#[cfg(test)]"):
            return lines[:i]
    return lines


def strip_comments(lines):
    out = []
    for line in lines:
        s = re.sub(r'"(\\.|[^"\\])*"', '""', line)  # string literals
        s = s.split("//", 1)[0]
        out.append(s)
    return "\n".join(out)


def use_paths(code):
    """Every path that starts with crate:: or super:: (inside use trees too)."""
    paths = []
    # Expand `use a::{b, c::{d}}` trees into full paths.
    for m in re.finditer(r"\buse\s+([^;]+);", code):
        paths.extend(expand_tree(m.group(1).replace("\n", " ")))
    for m in re.finditer(r"\b((?:crate|super|self)(?:::(?:super|[A-Za-z_][A-Za-z0-9_]*))+)", code):
        paths.append(m.group(1))
    return paths


def expand_tree(tree):
    tree = tree.strip()
    if tree.startswith("pub "):
        tree = tree[4:]
    # Find a top-level '{'.
    depth, brace = 0, -1
    for i, ch in enumerate(tree):
        if ch == "{":
            if depth == 0:
                brace = i
                break
            depth += 1
    if brace < 0:
        return [re.sub(r"\s+as\s+\w+$", "", tree).strip()]
    prefix = tree[:brace].rstrip(":").strip()
    inner = tree[brace + 1: tree.rfind("}")]
    parts, depth, cur = [], 0, ""
    for ch in inner:
        if ch == "," and depth == 0:
            parts.append(cur)
            cur = ""
            continue
        if ch == "{":
            depth += 1
        if ch == "}":
            depth -= 1
        cur += ch
    parts.append(cur)
    out = []
    for p in parts:
        p = p.strip()
        if not p:
            continue
        if p == "self":
            out.append(prefix)
            continue
        for sub in expand_tree(p):
            out.append(f"{prefix}::{sub}" if prefix else sub)
    return out


def resolve(path, here, modules):
    segs = path.split("::")
    if segs[0] == "crate":
        base, rest = (), segs[1:]
    elif segs[0] in ("super", "self"):
        base = here
        rest = segs
        while rest and rest[0] in ("super", "self"):
            if rest[0] == "super":
                base = base[:-1]
            rest = rest[1:]
    else:
        return None
    target = base
    for s in rest:
        cand = target + (s,)
        if cand in modules:
            target = cand
        else:
            break
    return target


def crate_graph(src_root):
    files = []
    for d, _, fs in os.walk(src_root):
        for f in fs:
            if f.endswith(".rs"):
                files.append(os.path.join(d, f))
    modules = {}
    for f in files:
        modules[module_of(src_root, f)] = f
    edges = {m: set() for m in modules}
    for m, f in modules.items():
        code = strip_comments(code_before_tests(open(f, encoding="utf-8").read()))
        for p in use_paths(code):
            t = resolve(p, m, modules)
            if t is None or t == m or m[: len(t)] == t:
                continue  # itself or an ancestor
            edges[m].add(t)
    return modules, edges


def sccs(edges):
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            out.append(comp)

    sys.setrecursionlimit(10000)
    for v in edges:
        if v not in index:
            visit(v)
    return out


def blank_literals(text):
    """`text` with comments, string and char literals replaced by spaces (newlines kept), so
    that braces inside them do not count."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            depth, j = 1, i + 2
            while j < n and depth:
                if text.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif text.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif re.match(r'(b?r#*")', text[i:i + 40]) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            m = re.match(r'b?r(#*)"', text[i:])
            end = '"' + m.group(1)
            j = text.find(end, i + m.end())
            j = n if j < 0 else j + len(end)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            out.append(re.sub(r"[^\n]", " ", text[i:j + 1]))
            i = j + 1
        elif c == "'":
            m = re.match(r"'(\\.|\\u\{[0-9a-fA-F]+\}|[^'\\])'", text[i:])
            if m:  # a char literal; otherwise a lifetime
                out.append(" " * m.end())
                i += m.end()
            else:
                out.append(c)
                i += 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def long_functions(path):
    """(line, name, length) of every function over FN_LIMIT lines before the file's tests."""
    code = blank_literals("\n".join(code_before_tests(open(path, encoding="utf-8").read())))
    found = []
    for m in re.finditer(r"\bfn\s+([A-Za-z_][A-Za-z0-9_]*)", code):
        j, paren = m.end(), 0
        while j < len(code):
            ch = code[j]
            if ch in "([":
                paren += 1
            elif ch in ")]":
                paren -= 1
            elif ch == ";" and paren == 0:
                j = -1  # a declaration without a body
                break
            elif ch == "{" and paren == 0:
                break
            j += 1
        if j < 0 or j >= len(code):
            continue
        depth, k = 0, j
        while k < len(code):
            if code[k] == "{":
                depth += 1
            elif code[k] == "}":
                depth -= 1
                if depth == 0:
                    break
            k += 1
        first = code.count("\n", 0, m.start()) + 1
        last = code.count("\n", 0, k) + 1
        if last - first + 1 > FN_LIMIT:
            found.append((first, m.group(1), last - first + 1))
    return found


def source_roots(root):
    crates = os.path.join(root, "crates")
    for c in sorted(os.listdir(crates)):
        src = os.path.join(crates, c, "src")
        if os.path.isdir(src):
            yield c, src
    py = os.path.join(root, "python", "src")
    if os.path.isdir(py):
        yield "python", py


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..")
    problems = []
    for c, src in source_roots(root):
        modules, edges = crate_graph(src)
        for comp in sccs(edges):
            if len(comp) > 1:
                names = sorted("::".join(m) or "(root)" for m in comp)
                problems.append(f"{c}: module cycle among {', '.join(names)}")
        for m, f in sorted(modules.items()):
            n = len(code_before_tests(open(f, encoding="utf-8").read()))
            if n > LIMIT:
                problems.append(f"{os.path.relpath(f, root)}: {n} lines before #[cfg(test)] (limit {LIMIT})")
            for line, name, length in long_functions(f):
                problems.append(
                    f"{os.path.relpath(f, root)}:{line}: fn {name} is {length} lines (limit {FN_LIMIT})"
                )
    for p in problems:
        print(p)
    if problems:
        sys.exit(1)
    print(
        f"module graph: no cycles; every file within {LIMIT} lines before its tests; "
        f"every function within {FN_LIMIT} lines"
    )


if __name__ == "__main__":
    main()
