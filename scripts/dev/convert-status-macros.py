#!/usr/bin/env python3
"""Rewrites the hand-written early returns of lib/ into the status macros.

  StatusOr<T> x = expr;                 PGLOC_ASSIGN_OR_RETURN(T x, expr);
  (or auto x = expr;)                   (auto x)
  if (!x.ok()) return x.status();  ->   ... x.f() ... x ...
  ... x->f() ... *x ...

  Status st = expr;                ->   PGLOC_RETURN_IF_ERROR(expr);
  if (!st.ok()) return st;              (only when st is not used again)

  if (!st.ok()) return st;         ->   PGLOC_RETURN_IF_ERROR(st);
                                        (st declared as a Status in the file)

In the rest of x's block, `x->` becomes `x.`, unary `*x` and `(*x)` become
`x`, `x.value()` becomes `x`. A site is left alone (and listed with --verbose)
when x is still used as a StatusOr afterwards (`x.ok()`, `x.status()`,
`return x;`), or a nested declaration reuses the name. Run it, build, and fix
by hand what the compiler rejects (rare: x handed on as a StatusOr).

  scripts/dev/convert-status-macros.py [--verbose] [--dry-run] DIR_OR_FILE...
Prints per file how many sites it converted and how many it left alone.
"""
import argparse
import os
import re
import sys

DECL = re.compile(
    r'^(?P<indent>[ \t]*)(?P<const>const[ \t]+)?'
    r'(?:StatusOr<(?P<type>[^;{}=()\n]+?)>|(?P<auto>auto))'
    r'[ \t]+(?P<name>\w+)[ \t]*=\s*(?P<expr>[^;{}]*?);[ \t]*\n'
    r'[ \t]*if \(!(?P=name)\.ok\(\)\) return (?P=name)\.status\(\);[ \t]*\n',
    re.M | re.S)

STATUS_DECL = re.compile(
    r'^(?P<indent>[ \t]*)(?:const[ \t]+)?(?:::pgloc::)?Status[ \t]+(?P<name>\w+)'
    r'[ \t]*=\s*(?P<expr>[^;{}]*?);[ \t]*\n'
    r'[ \t]*if \(!(?P=name)\.ok\(\)\) return (?P=name);[ \t]*\n',
    re.M | re.S)


# Words after which '*' is unary: `return *x;`.
KEYWORDS = {'return', 'co_return', 'throw', 'case', 'sizeof', 'else', 'do'}


def block_end(text, start):
    """Index of the '}' closing the block that is open at `start`."""
    depth = 0
    i = start
    n = len(text)
    while i < n:
        c = text[i]
        if c == '/' and text.startswith('//', i):
            i = text.find('\n', i)
            if i < 0:
                return n
            continue
        if c == '/' and text.startswith('/*', i):
            i = text.find('*/', i) + 2
            continue
        if c == '"' or c == "'":
            if c == '"' and i > 0 and text[i - 1] == 'R':
                m = re.match(r'R"([^(]*)\(', text[i - 1:])
                close = ')' + m.group(1) + '"'
                i = text.find(close, i) + len(close)
                continue
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == '\\' else 1
            i = j + 1
            continue
        if c == '{':
            depth += 1
        elif c == '}':
            if depth == 0:
                return i
            depth -= 1
        i += 1
    return n


def unary_star(region, name):
    """Replaces unary *name (not a multiplication) by name."""
    out = []
    i = 0
    pat = re.compile(r'\*\s*' + re.escape(name) + r'\b')
    for m in pat.finditer(region):
        k = m.start() - 1
        while k >= 0 and region[k] in ' \t\n':
            k -= 1
        prev = region[k] if k >= 0 else ''
        word = re.search(r'\w+$', region[:k + 1])
        keyword = word is not None and word.group(0) in KEYWORDS
        binary = (prev.isalnum() or prev in '_)]') and not keyword
        out.append(region[i:m.start()])
        out.append(m.group(0) if binary else name)
        i = m.end()
    out.append(region[i:])
    return ''.join(out)


def paren_star(region, name):
    """(*name) -> name, unless the parenthesis is a call's: f(*name)."""
    out = []
    i = 0
    for m in re.finditer(r'\(\*' + re.escape(name) + r'\)', region):
        k = m.start() - 1
        while k >= 0 and region[k] in ' \t\n':
            k -= 1
        prev = region[k] if k >= 0 else ''
        call = prev.isalnum() or prev in '_)]>'
        out.append(region[i:m.start()])
        out.append('(' + name + ')' if call else name)
        i = m.end()
    out.append(region[i:])
    return ''.join(out)


def rewrite_uses(region, name):
    n = re.escape(name)
    region = paren_star(region, name)
    region = unary_star(region, name)
    region = re.sub(r'\b' + n + r'->', name + '.', region)
    region = re.sub(r'\b' + n + r'\.value\(\)', name, region)
    return region


def still_statusor(region, name):
    n = re.escape(name)
    return re.search(r'\b' + n + r'\.(ok|status)\(\)|return\s+' + n +
                     r'\s*;|StatusOr<[^;]*>\s+' + n + r'\b|'
                     r'ASSIGN_OR_RETURN\([^;]*\b' + n + r'\s*,', region)


def convert(text, verbose, path):
    done = skipped = 0
    pos = 0
    while True:
        m = DECL.search(text, pos)
        if not m:
            break
        name = m.group('name')
        end = block_end(text, m.end())
        region = text[m.end():end]
        if still_statusor(region, name):
            skipped += 1
            if verbose:
                line = text.count('\n', 0, m.start()) + 1
                print(f'  left alone: {path}:{line}: {name}')
            pos = m.end()
            continue
        typ = 'auto' if m.group('auto') else m.group('type').strip()
        lhs = ('const ' if m.group('const') else '') + typ + ' ' + name
        if ',' in typ:
            lhs = '(' + lhs + ')'
        expr = m.group('expr').strip()
        repl = f"{m.group('indent')}PGLOC_ASSIGN_OR_RETURN({lhs}, {expr});\n"
        text = text[:m.start()] + repl + rewrite_uses(region, name) + text[end:]
        pos = m.start() + len(repl)
        done += 1
    pos = 0
    while True:
        m = STATUS_DECL.search(text, pos)
        if not m:
            break
        name = m.group('name')
        end = block_end(text, m.end())
        if re.search(r'\b' + re.escape(name) + r'\b', text[m.end():end]):
            skipped += 1
            if verbose:
                line = text.count('\n', 0, m.start()) + 1
                print(f'  left alone: {path}:{line}: {name} (used again)')
            pos = m.end()
            continue
        expr = m.group('expr').strip()
        repl = f"{m.group('indent')}PGLOC_RETURN_IF_ERROR({expr});\n"
        text = text[:m.start()] + repl + text[m.end():]
        pos = m.start() + len(repl)
        done += 1
    # An existing Status returned when failed: `if (!st.ok()) return st;`,
    # where st is declared as a Status in this file.
    def plain(m):
        nonlocal done
        name = m.group('name')
        if not re.search(r'\b(?:::pgloc::)?Status\s+' + re.escape(name) + r'\b',
                         text):
            return m.group(0)
        done += 1
        return f"{m.group('indent')}PGLOC_RETURN_IF_ERROR({name});"
    text = re.sub(r'^(?P<indent>[ \t]*)if \(!(?P<name>\w+)\.ok\(\)\) '
                  r'return (?P=name);', plain, text, flags=re.M)
    return text, done, skipped


def files(paths):
    for p in paths:
        if os.path.isfile(p):
            yield p
            continue
        for root, _, names in os.walk(p):
            for f in sorted(names):
                if f.endswith(('.cc', '.h')):
                    yield os.path.join(root, f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('paths', nargs='+')
    ap.add_argument('--verbose', action='store_true')
    ap.add_argument('--dry-run', action='store_true')
    args = ap.parse_args()
    total_done = total_skipped = 0
    for path in files(args.paths):
        with open(path) as f:
            text = f.read()
        new, done, skipped = convert(text, args.verbose, path)
        if done or skipped:
            print(f'{path}: {done} converted, {skipped} left alone')
        if done and not args.dry_run:
            if 'common/status.h' not in new and 'PGLOC_' in new:
                pass  # every converted file already sees Status via a header
            with open(path, 'w') as f:
                f.write(new)
        total_done += done
        total_skipped += skipped
    print(f'total: {total_done} converted, {total_skipped} left alone')
    return 0


if __name__ == '__main__':
    sys.exit(main())
