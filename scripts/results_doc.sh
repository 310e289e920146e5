#!/usr/bin/env bash
# Assembles docs/results.md from docs/results.md.in and the committed result files: every line
# `<!-- include PATH -->` is replaced by the file at PATH (relative to the repository), so the
# tables in the document are the ones the commands wrote, never typed by hand.
#   scripts/results_doc.sh          rewrite docs/results.md
#   scripts/results_doc.sh --check  exit 1 when docs/results.md differs from what it would write
set -euo pipefail
cd "$(dirname "$0")/.."
template=docs/results.md.in
target=docs/results.md
assemble() {
  local line path
  while IFS= read -r line || [ -n "$line" ]; do
    if [[ "$line" =~ ^\<\!--\ include\ ([^ ]+)\ --\>$ ]]; then
      path="${BASH_REMATCH[1]}"
      if [ ! -f "$path" ]; then
        echo "results_doc.sh: $template includes $path, which does not exist" >&2
        return 1
      fi
      cat "$path"
    else
      printf '%s\n' "$line"
    fi
  done < "$template"
}
if [ "${1:-}" = "--check" ]; then
  if ! diff -u "$target" <(assemble) >&2; then
    echo "results_doc.sh: $target is out of date; run scripts/results_doc.sh" >&2
    exit 1
  fi
  exit 0
fi
assemble > "$target.tmp"
mv "$target.tmp" "$target"
echo "wrote $target"
