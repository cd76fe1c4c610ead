#!/usr/bin/env bash
# Regenerates the option tables of docs/calibrator.md from the code (mfcalib options --markdown),
# between its BEGIN/END GENERATED OPTIONS lines. Needs a build. OptionDocs.* fails while stale.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/tools/mfcalib
[ -x "$bin" ] || { echo "update-option-docs.sh: build first (scripts/build.sh): $bin not found" >&2; exit 1; }
page=docs/calibrator.md
tables=$(mktemp)
trap 'rm -f "$tables" "$tables.page"' EXIT
"$bin" options --markdown > "$tables"
python3 - "$page" "$tables" "$tables.page" <<'PY'
import sys
page, tables, out = sys.argv[1:4]
text = open(page).read()
begin = "<!-- BEGIN GENERATED OPTIONS (mfcalib options --markdown) -->"
end = "<!-- END GENERATED OPTIONS -->"
if begin not in text or end not in text:
    sys.exit(f"update-option-docs.sh: {page} has no '{begin}' ... '{end}' lines")
head, rest = text.split(begin, 1)
_, tail = rest.split(end, 1)
open(out, "w").write(head + begin + "\n" + open(tables).read() + end + tail)
PY
mv "$tables.page" "$page"
echo "update-option-docs.sh: $page updated"
