#!/usr/bin/env python3
"""Files small enough to read at once, functions short enough to follow
(issue 23): no source file of the kernel, plugins, programs or tools over
400 lines, no function over 60.

C++ functions are found by their braces: a '{' at namespace or class scope
that follows a parameter list ends a signature, and the body runs to its
matching '}' (strings, characters and comments are blanked first). Python
functions come from the ast module. Tests are not held to it.
Usage: check_sizes.py [SOURCE_ROOT]   (exit 1 naming every file and function over)
"""
import ast
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import source_check  # noqa: E402

MAX_FILE, MAX_FUNCTION = 400, 60
FOLDERS = ("core", "plugins", "apps", "tools", "python", "bench", "fuzz", "templates")
CXX = (".cpp", ".hpp", ".h", ".cc")
# A string or character literal, or a comment, blanked so its braces do not count.
TOKENS = re.compile(r'R"(?P<delim>[^(\s]*)\((?:.|\n)*?\)(?P=delim)"|"(?:\\.|[^"\\\n])*"|'
                    r"'(?:\\.|[^'\\\n])*'|//[^\n]*|/\*(?:.|\n)*?\*/")
# What ends a function signature just before its body's '{'.
SIGNATURE_END = re.compile(r"\)\s*(?:const\s*)?(?:noexcept\s*)?(?:override\s*|final\s*)*(?:->\s*[\w:<>,\s*&]+)?$")
SCOPE_OPENER = re.compile(r"\b(?:namespace|class|struct|union|enum)\b[^;{}()]*$|\bextern\s+\"C\"\s*$")
CONTROL = re.compile(r"\b(?:if|for|while|switch|catch)\s*\(")


def blank(text):
    return TOKENS.sub(lambda m: re.sub(r"[^\n]", " ", m.group(0)), text)


def function_name(head):
    """The name before the parameter list that `head` (the text before a body's '{') ends with."""
    end = head.rindex(")")
    depth = 0
    for j in range(end, -1, -1):
        depth += {")": 1, "(": -1}.get(head[j], 0)
        if depth == 0:
            name = re.search(r"([~\w:]+(?:operator\W+)?)\s*(?:<[^<>]*>)?\s*$", head[:j])
            return name.group(1) if name else "?"
    return "?"


def cxx_functions(text):
    """(first line, line count, signature) of every function defined at namespace or class scope."""
    code = blank(text)
    out, stack, start = [], [], 0  # stack: 'scope' or ('function', line, signature) or 'block'
    for i, ch in enumerate(code):
        if ch == "{":
            before = code[start:i]
            start = i + 1
            inside_function = any(isinstance(s, tuple) or s == "block" for s in stack)
            head = before.rstrip()
            if inside_function:
                stack.append("block")
            elif SCOPE_OPENER.search(head) or head.endswith("="):
                stack.append("scope")
            elif SIGNATURE_END.search(head) and not CONTROL.search(head.split(";")[-1]):
                line = code.count("\n", 0, i) + 1
                stack.append(("function", line, function_name(head)))
            else:
                stack.append("scope")  # an initializer or a lambda at namespace scope: not a function body
        elif ch == "}":
            start = i + 1
            if stack:
                top = stack.pop()
                if isinstance(top, tuple):
                    out.append((top[1], code.count("\n", 0, i) + 1 - top[1] + 1, top[2]))
        elif ch == ";":
            start = i + 1
    return out


def python_functions(text, path):
    return [(n.lineno, n.end_lineno - n.lineno + 1, n.name) for n in ast.walk(ast.parse(text, path))
            if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))]


def main(root):
    problems = []
    files = 0
    for folder in FOLDERS:
        for base, _, names in os.walk(os.path.join(root, folder)):
            for name in sorted(names):
                if not name.endswith(CXX + (".py",)):
                    continue
                path = os.path.join(base, name)
                rel = os.path.relpath(path, root)
                with open(path, encoding="utf-8") as f:
                    text = f.read()
                files += 1
                lines = text.count("\n")
                if lines > MAX_FILE:
                    problems.append(f"{rel}: {lines} lines (at most {MAX_FILE}): split it by what its parts do")
                functions = python_functions(text, rel) if name.endswith(".py") else cxx_functions(text)
                for line, length, what in functions:
                    if length > MAX_FUNCTION:
                        problems.append(f"{rel}:{line}: function '{what}' is {length} lines (at most {MAX_FUNCTION})")
    source_check.finish(problems, f"sizes: {files} files, none over {MAX_FILE} lines, no function over {MAX_FUNCTION}")


if __name__ == "__main__":
    main(source_check.source_root(sys.argv))
