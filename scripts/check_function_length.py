#!/usr/bin/python3
"""The function-length rule, checked: no function in src/ or python/ (*.cc and *.h) is longer
than N lines (default 80), counted from the line of its opening brace to the line of its
closing brace. A function is a brace block outside any other function whose head (the text
since the previous `;`, `{` or `}`) ends like a signature: `)` followed by qualifiers (const,
override, noexcept, a trailing return type ...) or a constructor's initializer list. Lambdas
and blocks inside a function count as part of it; class, struct and namespace bodies are not
functions, their member functions are. Comments, string and character literals and
preprocessor lines are ignored. This is a scanner, not a C++ parser: code that hides braces in
macros or opens a brace in both branches of an #if can fool it.

    scripts/check_function_length.py [REPO] [--max N]
        prints `file:line name length` for each function over N lines (line: where its head
        starts); exit 0: none; 1: some
"""
import argparse
import os
import re
import sys

SCANNED = ("src", "python")
EXTENSIONS = (".cc", ".h")

# a type or namespace body: its members are scanned like top-level code
SCOPE_HEAD = re.compile(r"\b(namespace|class|struct|union|enum)\b[^()]*$|^\s*extern\s*$")
# `...)` then qualifiers and an optional trailing return type
SIGNATURE_END = re.compile(
    r"\)\s*(?:const\b|volatile\b|override\b|final\b|mutable\b|noexcept\b\s*(?:\([^()]*\))?|"
    r"&&|&|\s)*(?:->\s*[^;{}=]+)?$")
# a constructor's initializer list: `...) : member(...), member{...}`
INITIALIZER_LIST = re.compile(r"\)\s*(?:noexcept\b\s*)?:(?!:)[^;]*[)}]$")
# the name before the parameter list: `ns::Class::Name(` or `operator==(`
NAME = re.compile(r"((?:~?[A-Za-z_]\w*\s*::\s*)*(?:operator\s*(?:\(\)|[^\s(]+)|~?[A-Za-z_]\w*))"
                  r"\s*(?:<[^()]*>)?\s*\($")


def without_preprocessor(text):
    """`text` with its preprocessor lines (and their backslash continuations) blanked."""
    lines = text.split("\n")
    continued = False
    for i, line in enumerate(lines):
        if continued or line.lstrip().startswith("#"):
            continued = line.rstrip().endswith("\\")
            lines[i] = ""
    return "\n".join(lines)


def blank(s):
    """`s` as spaces, its newlines kept."""
    return re.sub(r"[^\n]", " ", s)


def code_of(text):
    """`text` with comments, literals and preprocessor lines blanked (newlines kept)."""
    text = without_preprocessor(text)
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        after_word = i > 0 and (text[i - 1].isalnum() or text[i - 1] == "_")
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
        elif c == "R" and not after_word and re.match(r'R"[^()\\\s]{0,16}\(', text[i:i + 20]):
            delimiter = text[i + 2:text.index("(", i)]
            end = text.find(")" + delimiter + '"', i)
            j = n if end < 0 else end + len(delimiter) + 2
        elif c == '"' or (c == "'" and not after_word):  # not a digit separator (1'000)
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
        else:
            out.append(c)
            i += 1
            continue
        out.append(blank(text[i:j]))
        i = j
    return "".join(out)


def functions(text):
    """(name, head line, brace line, closing line) of every function in `text` (1-based)."""
    found = []
    stack = []  # the open braces outside functions: "scope" or "init"
    head, head_line = [], None
    function = None  # (name, head line, brace line) of the function being read
    depth = 0  # brace depth inside it
    line = 1
    for c in code_of(text):
        if c == "\n":
            line += 1
            if function is None and head:
                head.append(" ")
            continue
        if function is not None:
            depth += (c == "{") - (c == "}")
            if depth == 0:
                found.append(function + (line,))
                function = None
                head, head_line = [], None
            continue
        if c == "{":
            h = " ".join("".join(head).split())
            if SCOPE_HEAD.search(h):
                stack.append("scope")
                head, head_line = [], None
            elif SIGNATURE_END.search(h) or INITIALIZER_LIST.search(h):
                function = (name_of(h), head_line or line, line)
                depth = 1
            else:  # a braced initializer: part of the declaration it is in
                stack.append("init")
                head.append("{")
        elif c == "}":
            if stack and stack.pop() == "init":
                head.append("}")
            else:
                head, head_line = [], None
        elif c == ";":
            head, head_line = [], None
        else:
            if head_line is None and not c.isspace():
                head_line = line
            head.append(c)
    return found


def name_of(head):
    """The function's name in its head (`lambda` when it has none)."""
    depth = 0
    for i, c in enumerate(head):  # the first `(` at template depth 0 opens the parameters
        if c == "<":
            depth += 1
        elif c == ">" and depth > 0:
            depth -= 1
        elif c == "(" and depth == 0:
            m = NAME.search(head[:i + 1])
            return re.sub(r"\s+", "", m.group(1)) if m else "lambda"
    return "?"


def sources(root):
    for base in SCANNED:
        for d, dirs, names in os.walk(os.path.join(root, base)):
            dirs.sort()
            for n in sorted(names):
                if n.endswith(EXTENSIONS):
                    yield os.path.relpath(os.path.join(d, n), root)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("repo", nargs="?",
                        default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    parser.add_argument("--max", type=int, default=80, help="longest allowed function, lines")
    args = parser.parse_args()
    root = os.path.abspath(args.repo)
    long_ones = []
    for path in sources(root):
        with open(os.path.join(root, path), encoding="utf-8", errors="replace") as f:
            text = f.read()
        for name, first, brace, last in functions(text):
            length = last - brace + 1
            if length > args.max:
                long_ones.append((path, first, name, length))
    for path, first, name, length in long_ones:
        print(f"{path}:{first} {name} {length}")
    if long_ones:
        print(f"check_function_length: {len(long_ones)} function(s) over {args.max} lines")
        return 1
    print(f"check_function_length: no function over {args.max} lines in "
          f"{' and '.join(s + '/' for s in SCANNED)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
