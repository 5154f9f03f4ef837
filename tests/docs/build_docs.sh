#!/usr/bin/env bash
# ctest docs_build: `mkdocs build --strict` of the repository's site into BUILD_DIR/docs-site, so that
# a broken page, a page missing from the nav or a link to a missing page fails (anchors are checked by
# check_links.py). Without mkdocs it exits 77 (ctest: skipped), except under CI=true, where every test
# must run: there it fails. Usage: build_docs.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
source_dir=$1
build_dir=$2
if ! command -v mkdocs >/dev/null 2>&1; then
  if [ "${CI:-}" = "true" ]; then
    echo "build_docs: mkdocs is not installed, and under CI=true the docs build must run (tools/install_deps.sh installs it)" >&2
    exit 1
  fi
  echo "build_docs: mkdocs is not installed: skipping the docs build"
  exit 77
fi
mkdocs build --strict --quiet --config-file "$source_dir/mkdocs.yml" --site-dir "$build_dir/docs-site"
echo "build_docs: mkdocs build --strict: $(find "$build_dir/docs-site" -name '*.html' | wc -l) pages in $build_dir/docs-site"
