#!/usr/bin/env bash
# The pictures: the committed results/ redrawn from their CSVs (text in the one embedded
# font, outlined in the SVGs and on the canvas; axes to 100 %; chance lines; whiskers
# explained; colour bars; distinct object names), `alsm-sim plot` equal to the sweep's own
# drawing, and the committed pictures up to date. Needs only cargo; no system fonts.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test -p alsm-sim --test figures
cargo test -p alsm-sim --lib -- typeset world::tests::objects_of_a_scene_have_distinct_names
