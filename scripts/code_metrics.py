#!/usr/bin/python3
"""Size metrics of the C++ core: files per folder, public headers, longest files and functions.

Usage: scripts/code_metrics.py [--root DIR] [--top N] [--max-file-lines L] [--max-function-lines F]

Prints the number of source files (.cpp, .h) in each folder under core/src, the number of
public headers in core/include/ibl, the N longest files and the N longest functions of core/
(core/src and core/include). With --max-file-lines or --max-function-lines it also lists
everything over the limit and exits 1 if there is any.

The function lengths are a HEURISTIC, not a C++ parser: comments, string and character
literals are blanked out, then braces are matched. A `{` opens a function body when every
enclosing brace is a namespace, class, struct, union or `extern "C"` scope and the text before
it (back to the previous `;`, `{` or `}`) holds a `)` and is not an initialiser (`= {`). A
function's length counts from the line where its declaration text starts to the line of its
closing brace, both included. Lambdas and local classes count inside their enclosing
function; templates and macros that hide braces can confuse it.
"""

import argparse
import os
import re
import sys

SCOPE_WORDS = re.compile(r'(namespace|class|struct|union|enum)\b|extern\s*"C"')


def blank_comments_and_strings(text):
    """The text with comments and literals replaced by spaces (newlines kept)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith('//', i):
            j = text.find('\n', i)
            j = n if j < 0 else j
            out.append(' ' * (j - i))
            i = j
        elif text.startswith('/*', i):
            j = text.find('*/', i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r'[^\n]', ' ', text[i:j]))
            i = j
        elif text.startswith('R"', i) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == '_')):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            if m:
                end = text.find(')' + m.group(1) + '"', i)
                j = n if end < 0 else end + len(m.group(1)) + 2
                out.append('""' + re.sub(r'[^\n]', ' ', text[i + 2:j]))
                i = j
            else:
                out.append(c)
                i += 1
        elif c in '"\'':
            # A digit separator (1'000) is not a character literal.
            if c == "'" and i > 0 and text[i - 1].isalnum() and i + 1 < n and text[i + 1].isalnum():
                out.append(' ')
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != '\n':
                j += 2 if text[j] == '\\' else 1
            j = min(j + 1, n)
            out.append(c + ' ' * (j - i - 2) + c if j - i >= 2 else c)
            i = j
        else:
            out.append(c)
            i += 1
    return ''.join(out)


def functions(path):
    """(name, first line, last line) of every function body found by the heuristic."""
    with open(path, encoding='utf-8', errors='replace') as f:
        text = blank_comments_and_strings(f.read())
    # Preprocessor lines hold no function bodies; blank them so their text does not join a header.
    text = re.sub(r'(?m)^[ \t]*#.*$', lambda m: ' ' * len(m.group(0)), text)
    found = []
    stack = []  # (kind, name, start line)
    header_start = 0  # offset where the current statement's text starts
    line = 1
    for i, c in enumerate(text):
        if c == '\n':
            line += 1
        elif c == '{':
            header = text[header_start:i]
            stripped = header.strip()
            lead = len(header) - len(header.lstrip())
            start_line = line - header[lead:].count('\n') if stripped else line
            in_scopes = all(kind == 'scope' for kind, _, _ in stack)
            decl = re.sub(r'^template\s*<.*?>\s*', '', stripped, flags=re.S)
            if SCOPE_WORDS.match(decl) or not decl:
                kind = 'scope' if in_scopes else 'other'
            elif in_scopes and ')' in stripped and not re.search(r'=\s*$', stripped):
                kind = 'function'
            else:
                kind = 'other'
            name = ''
            if kind == 'function':
                m = re.search(r'([~\w:]+(?:\s*<[^()]*>)?|operator\s*[^\s(]+)\s*\(', stripped)
                name = m.group(1) if m else stripped[:40]
            stack.append((kind, name, start_line))
            header_start = i + 1
        elif c == '}':
            if stack:
                kind, name, start_line = stack.pop()
                if kind == 'function':
                    found.append((name, start_line, line))
            header_start = i + 1
        elif c == ';':
            header_start = i + 1
    return found


def count_lines(path):
    with open(path, encoding='utf-8', errors='replace') as f:
        return sum(1 for _ in f)


def sources(folder):
    for dirpath, _, names in os.walk(folder):
        for name in sorted(names):
            if name.endswith(('.cpp', '.h', '.hpp', '.cc')):
                yield os.path.join(dirpath, name)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--root', default=os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
    parser.add_argument('--top', type=int, default=10)
    parser.add_argument('--max-file-lines', type=int)
    parser.add_argument('--max-function-lines', type=int)
    args = parser.parse_args()
    root = os.path.normpath(args.root)
    src = os.path.join(root, 'core', 'src')
    include = os.path.join(root, 'core', 'include', 'ibl')

    print('Files per folder under core/src (.cpp + .h):')
    total = 0
    for entry in sorted(os.listdir(src)):
        folder = os.path.join(src, entry)
        if os.path.isdir(folder):
            files = list(sources(folder))
            cpp = sum(1 for f in files if f.endswith(('.cpp', '.cc')))
            total += len(files)
            print(f'  {entry + "/":<12} {len(files):3d}  ({cpp} .cpp, {len(files) - cpp} .h)')
    print(f'  {"total":<12} {total:3d}')
    public = [f for f in os.listdir(include) if f.endswith('.h')]
    print(f'Public headers in core/include/ibl: {len(public)}')

    files = [(count_lines(f), os.path.relpath(f, root)) for d in (src, include) for f in sources(d)]
    files.sort(reverse=True)
    print(f'Longest files (lines):')
    for n, f in files[:args.top]:
        print(f'  {n:5d}  {f}')

    funcs = []
    for _, f in files:
        for name, a, b in functions(os.path.join(root, f)):
            funcs.append((b - a + 1, f, a, name))
    funcs.sort(key=lambda t: (-t[0], t[1], t[2]))
    print(f'Longest functions (lines, heuristic):')
    for n, f, a, name in funcs[:args.top]:
        print(f'  {n:5d}  {f}:{a}  {name}')

    bad = 0
    if args.max_file_lines is not None:
        over = [(n, f) for n, f in files if n > args.max_file_lines]
        print(f'Files over {args.max_file_lines} lines: {len(over)}')
        for n, f in over:
            print(f'  {n:5d}  {f}')
        bad += len(over)
    if args.max_function_lines is not None:
        over = [t for t in funcs if t[0] > args.max_function_lines]
        print(f'Functions over {args.max_function_lines} lines: {len(over)}')
        for n, f, a, name in over:
            print(f'  {n:5d}  {f}:{a}  {name}')
        bad += len(over)
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
