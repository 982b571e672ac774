#!/bin/sh
# Usage: check_exports.sh LIBRARY HEADER
# The shared library's dynamic symbol table must hold exactly the functions the header
# declares with IBL_C_API: nothing else leaks out (the core, its templates, the C++ runtime
# pieces it instantiates), and nothing declared is missing.
set -eu
lib=$1
header=$2
exported=$(nm -D --defined-only "$lib" | awk '{print $NF}' | sed 's/@.*//' | sort -u)
declared=$(grep 'IBL_C_API' "$header" | grep -o 'ibl_[a-z0-9_]*(' | tr -d '(' | sort -u)
if [ -z "$declared" ]; then
  echo "no IBL_C_API functions found in $header" >&2
  exit 1
fi
status=0
others=$(printf '%s\n' "$exported" | grep -v '^ibl_' || true)
if [ -n "$others" ]; then
  echo "exported but not ibl_*:" >&2
  printf '  %s\n' $others >&2
  status=1
fi
extra=$(printf '%s\n' "$exported" | grep '^ibl_' | grep -vxF "$declared" || true)
if [ -n "$extra" ]; then
  echo "exported ibl_* not declared in the header:" >&2
  printf '  %s\n' $extra >&2
  status=1
fi
missing=$(printf '%s\n' "$declared" | grep -vxF "$exported" || true)
if [ -n "$missing" ]; then
  echo "declared in the header but not exported:" >&2
  printf '  %s\n' $missing >&2
  status=1
fi
if [ $status -eq 0 ]; then
  echo "$(printf '%s\n' "$declared" | wc -l) functions exported, nothing else"
fi
exit $status
