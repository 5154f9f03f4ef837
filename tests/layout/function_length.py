#!/usr/bin/env python3
"""No function longer than 100 lines outside tests/ (STYLE: a function does one thing; long ones are split
into well-named pieces).

A function's length is its definition's line span: from the first line of its declaration (template
header and return type included) to its closing brace. Lambdas and local classes count towards the
function that holds them; member functions defined in a class body count on their own. The reader is a
brace matcher over the code with comments, string and character literals (raw strings included) and
preprocessor lines blanked out; a `{` opens a function body when what precedes it since the last `;`,
`{` or `}` ends in a parameter list (`)` then optional qualifiers, a trailing return type, or a
constructor's member initialisers) and does not start with a class, namespace or `=`.
Usage: function_length.py SOURCE_DIR | --self-test
"""
import os
import re
import sys
import tempfile

MAX_LINES = 100
FOLDERS = ["voxel", "bridge", "sim", "tools"]



def blank(text):
    """`text` with comments, literals and preprocessor lines replaced by spaces (newlines kept)."""
    out = []
    i, n = 0, len(text)
    line_start = True
    while i < n:
        c = text[i]
        if line_start and c == "#" :
            # A preprocessor line, with its continuations.
            j = i
            while j < n and text[j] != "\n":
                if text[j] == "\\" and j + 1 < n and text[j + 1] == "\n":
                    j += 2
                    out.append(" \n")
                    continue
                out.append(" ")
                j += 1
            i = j
            continue
        if c == "\n":
            out.append(c)
            line_start = True
            i += 1
            continue
        if not c.isspace():
            line_start = False
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "R" and i + 1 < n and text[i + 1] == '"' and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            end = text.find(")" + m.group(1) + '"', i + m.end())
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'":
            if c == "'" and i > 0 and text[i - 1].isalnum():  # a digit separator: 1'000'000
                out.append(" ")
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(" " * (j - i))
            i = j
        else:
            out.append(c)
            i += 1
    return "".join(out)


HEAD_SPLIT = re.compile(r"[;{}]")
NOT_FUNCTION = re.compile(r"^\s*(template\s*<.*>\s*)?(class|struct|union|enum|namespace|extern)\b|=\s*$|\b(return|throw)\b")
# After the closing ')' of a parameter list: cv and ref qualifiers, noexcept(...), override, final,
# a trailing return type, requires-clauses are not handled (none in this code), or a member
# initialiser list.
TAIL = re.compile(r"\)\s*(const|volatile|&|&&|noexcept(\s*\([^()]*\))?|override|final|mutable|\s)*"
                  r"(->\s*[\w:<>,*&\s]+)?\s*(:\s*[\w:]+\s*[({].*)?$", re.S)
CONTROL = re.compile(r"\b(if|for|while|switch|catch|do|else|try)\s*(\(|$)")


def functions(code):
    """(name, first_line, last_line) of each function definition at namespace or class scope."""
    found = []
    stack = []  # one entry per open '{': "scope" (namespace, class, extern), "function" or "other"
    head_start = 0  # offset where the current declaration's head starts
    i, n = 0, len(code)
    while i < n:
        c = code[i]
        if c in ";}":
            if c == "}" and stack:
                kind, name, start = stack.pop()
                if kind == "function":
                    found.append((name, code.count("\n", 0, start) + 1, code.count("\n", 0, i) + 1))
            head_start = i + 1
        elif c == "{":
            head = code[head_start:i]
            inside = [k for k, _, _ in stack]
            if "function" in inside or "other" in inside:
                stack.append(("other", "", 0))
            else:
                kind, name = classify(head)
                first = head_start + (len(head) - len(head.lstrip()))
                stack.append((kind, name, first))
            head_start = i + 1
        i += 1
    return found


def classify(head):
    flat = " ".join(head.split())
    if not flat or NOT_FUNCTION.search(flat):
        return "scope", ""
    # The parameter list: the last top-level (...) before the tail.
    depth = 0
    close = -1
    for k in range(len(flat) - 1, -1, -1):
        if flat[k] == ")" and depth == 0 and TAIL.match(flat[k:]):
            close = k
            break
    if close < 0:
        return "scope", ""
    depth = 0
    for k in range(close, -1, -1):
        if flat[k] == ")":
            depth += 1
        elif flat[k] == "(":
            depth -= 1
            if depth == 0:
                before = flat[:k].rstrip()
                m = re.search(r"(operator\s*\S+|~?[A-Za-z_]\w*)\s*(<[^()]*>)?$", before)
                if not m or CONTROL.search(flat[max(0, k - 10):k + 1]):
                    return "other", ""
                name = m.group(1)
                if name in ("if", "for", "while", "switch", "catch", "return", "sizeof", "decltype", "alignof"):
                    return "other", ""
                return "function", name
    return "scope", ""


def check(source):
    problems = []
    count = 0
    for top in FOLDERS:
        for dirpath, _, files in os.walk(os.path.join(source, top)):
            for name in sorted(files):
                if not name.endswith((".h", ".cc")):
                    continue
                full = os.path.join(dirpath, name)
                rel = os.path.relpath(full, source).replace(os.sep, "/")
                with open(full, encoding="utf-8") as f:
                    code = blank(f.read())
                for fn, first, last in functions(code):
                    count += 1
                    lines = last - first + 1
                    if lines > MAX_LINES:
                        problems.append(f"{rel}:{first}: {fn} is {lines} lines; split it into functions of at most "
                                        f"{MAX_LINES} lines")
    return problems, count


def self_test():
    body = "\n".join(f"  x += {k};" for k in range(98))
    ok_fn = "int Fits(int x) {\n" + "\n".join(f"  x += {k};" for k in range(98)) + "\n}\n"  # 100 lines
    long_fn = ("template <class T>\nT TooLong(T x) const noexcept\n    {\n" + body + "\n}\n")  # 102 lines
    member = ("struct S {\n  int Member(int x) {\n    auto f = [&](int y) {\n      return y;\n    };\n" + body +
              "\n    return f(x);\n  }\n};\n")  # Member: 104 lines
    tricky = 'const char* s = "{ not a function ( ) {";\n// void Comment() {\nnamespace n {\nint Short() { return 1; }\n}\n'
    with tempfile.TemporaryDirectory() as tmp:
        os.makedirs(os.path.join(tmp, "sim", "room"))
        for top in FOLDERS:
            os.makedirs(os.path.join(tmp, top), exist_ok=True)
        with open(os.path.join(tmp, "sim", "room", "a.cc"), "w") as f:
            f.write(tricky + ok_fn + long_fn + member)
        # A command's Main is held to the rule like any function.
        rom_main = "int RomMain(int argc, char** argv) {\n" + body + "\n  return argc;\n}\n"  # 101 lines
        with open(os.path.join(tmp, "tools/rom_command.cc"), "w") as f:
            f.write(rom_main)
        problems, count = check(tmp)
    got = sorted(p.split(": ")[0] + " " + p.split(": ")[1].split(" ")[0] for p in problems)
    expected = ["sim/room/a.cc:106 TooLong", "sim/room/a.cc:209 Member", "tools/rom_command.cc:1 RomMain"]
    if got != expected or count != 5:
        print(f"function_length self-test: expected {expected} among 5 functions, got {got} among {count}")
        return 1
    print(f"function_length self-test: the three planted functions over {MAX_LINES} lines were found, nothing else")
    return 0


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--self-test":
        return self_test()
    source = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
    problems, count = check(source)
    for p in problems:
        print(p)
    print(f"function_length: {count} functions, {len(problems)} over {MAX_LINES} lines")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
