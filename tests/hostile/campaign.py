#!/usr/bin/env python3
"""The hostile-input campaign of issue 13, re-measurable at any time (ctest: hostile_campaign).

    campaign.py JOINTSYNTH_EXE SCENES_DIR [--keep DIR] [--only CATEGORY[,CATEGORY]] [--list]

Each case is one line of CASES below:

    category | name | command | expected exit | expected message fragment | paths that must not exist

- command: a bash command line; {js} is the jointsynth executable, {w} the work folder (fixtures
  are made there first), {scenes} the bundled scenes folder; `py:NAME` runs the Python check NAME
  (the studio's socket-level cases) instead.
- expected exit: an integer; the case fails on any other exit code, on a timeout (a hang), or on a
  death by a signal (a crash).
- expected fragment: must occur in stderr+stdout (empty: not checked); for an expected failure
  (exit 1) stderr must also be a single line.
- must not exist: comma-separated paths (relative to {w}) that must be absent afterwards (no partial
  output, no empty output folder). Besides, no `.tmp-` temporary may be left anywhere under {w}.

At the end it prints a table category x verdict (pass, crash, hang, exit, message, partial) and
exits 1 if any case did not pass.
"""
import argparse
import collections
import http.client
import os
import shutil
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time

# category | name | command | exit | fragment | must not exist
CASES = r"""
default-path | simulate robust scene with report | {js} simulate {w}/default.toml --out {w}/run --threads 2 --quiet | 0 | | 
default-path | report files written | test -s {w}/run/animation.mp4 -a -s {w}/run/index.html -a -s {w}/run/poster.png | 0 | |
default-path | render run (gif) | {js} render {w}/run --format gif --size 160x120 --out {w}/run.gif | 0 | |
default-path | render scene at a pose | {js} render {w}/default.toml --pose 0,0,0,0,0,0 --format png --size 160x120 --out {w}/pose.png | 0 | |
default-path | export vtp | {js} export {w}/run --format vtp --out {w}/export_vtp | 0 | |
default-path | export stl | {js} export {w}/run --format stl --out {w}/export_stl | 0 | |
default-path | no animation debris in run | test -z "$(ls -A {w}/run | grep tmp-)" | 0 | |
bombs | box 100000^3 | {js} scene {w}/bomb_box.toml | 1 | body[1].shape: a grid of 100000 x 100000 x 100000 voxels has 100000 along x, more than the cap of 65536 |
bombs | box 3000^3 | {js} scene {w}/bomb_box3000.toml | 1 | more than the cap of 268435456 (2^28) voxels |
bombs | box 1000^3 | {js} scene {w}/bomb_box1000.toml | 1 | = 1e+09 voxels is more than the cap of 268435456 |
bombs | lattice bomb | {js} scene {w}/bomb_lattice.toml | 1 | body[1].lattice: a grid of 2e+06 x 2e+06 x 2e+06 voxels |
bombs | sphere 1e12 | {js} scene {w}/bomb_sphere.toml | 1 | body[1].shape: a grid of 1e+12 |
bombs | phantom-joint --voxel-mm 0.001 | {js} phantom-joint --kind barrel --inclination-deg 40 --deviation-deg 10 --voxel-mm 0.001 --out {w}/pj_bomb | 1 | voxel_mm: a voxel of 0.001 mm makes a grid of | pj_bomb/labels.nii.gz
bombs | exhaustive 10^6 x 10^6 | {js} scene {w}/bomb_grid.toml | 1 | exhaustive: a grid of 1000000 x 1000000 = 1e+12 poses per step is more than the cap |
bombs | exhaustive 10^5 passes | {js} scene {w}/grid_1e5.toml | 0 | |
bombs | CT-sized lattice passes | {js} scene {w}/lattice_ct.toml | 0 | |
hangs | accuracy_mm 1e-300 | {js} scene {w}/accuracy.toml | 1 | contact_volume.accuracy_mm: expected a number of mm in [1e-6, 10], got 1e-300 |
hangs | scene /dev/zero | {js} scene /dev/zero | 1 | /dev/zero: is not a regular file (a device, FIFO or socket); expected a scene file |
hangs | scene FIFO | {js} scene {w}/fifo.toml | 1 | is not a regular file (a device, FIFO or socket) |
hangs | scene over 1 MiB | {js} scene {w}/big.toml | 1 | more than the cap of 1 MiB for a scene file |
hangs | mesh /dev/zero | {js} voxelize {w}/zero.stl {w}/v_dev.nii --voxel-mm 1 | 1 | is not a regular file (a device, FIFO or socket); expected a mesh file | v_dev.nii
hangs | segment script /dev/zero | {js} segment {w}/ph.nii.gz --script /dev/zero --out {w}/seg_dev.nii | 1 | is not a regular file | seg_dev.nii
overflow | maximum_mm 1e9 | {js} scene {w}/maximum.toml | 1 | contact_volume.maximum_mm: expected a number of mm in (0, 1000], got 1e+09 |
overflow | step_mm -1e-9 | {js} scene {w}/step.toml | 1 | contact_volume.step_mm: expected a non-zero number of mm with 1e-4 <= |step_mm| <= 1000 |
overflow | steps over the cap | {js} scene {w}/steps.toml | 1 | makes 10000000 V0 search steps; expected at most 1000000 |
nan-spacing | resample NaN spacing | {js} resample {w}/nan.nii {w}/nan_out.nii | 1 | pixdim: pixdim[1] (the voxel spacing along x) must be a finite non-zero number, got nan | nan_out.nii
nan-spacing | reformat NaN spacing | {js} reformat {w}/nan.nii {w}/nan_out.mha --axes y,x,z | 1 | pixdim | nan_out.mha
nan-spacing | resample inf origin | {js} resample {w}/inf_origin.nii {w}/inf_out.nii | 1 | qoffset_x: must be finite | inf_out.nii
nan-spacing | resample NaN MetaImage spacing | {js} resample {w}/nan.mhd {w}/nan_mhd_out.nii | 1 | nan.mhd: ElementSpacing: must be finite numbers, got "nan 1 1" | nan_mhd_out.nii
threads | validate --threads 0 | {js} validate --threads 0 | 1 | --threads: expected an integer 1 … 256 (worker threads), got 0 |
threads | validate --threads -1 | {js} validate --threads -1 | 1 | --threads: expected an integer 1 … 256 (worker threads), got -1 |
threads | validate --threads 100000 | {js} validate --threads 100000 | 1 | --threads: expected an integer 1 … 256 (worker threads), got 100000 |
threads | simulate --threads 0 | {js} simulate {w}/default.toml --out {w}/run_t0 --threads 0 | 1 | --threads: expected an integer 1 … 256 (worker threads), got 0 | run_t0
threads | compare --threads 300 | {js} compare {w}/default.toml --out {w}/cmp_t --threads 300 | 1 | --threads: expected an integer 1 … 256 (worker threads), got 300 | cmp_t
threads | render --threads 0 | {js} render {w}/run --threads 0 --out {w}/r_t0.gif --format gif | 1 | --threads: expected an integer 1 … 256 (worker threads), got 0 | r_t0.gif
threads | voxelize --threads -1 | {js} voxelize {w}/cube.stl {w}/vt.nii --voxel-mm 1 --threads -1 | 1 | --threads: expected an integer 1 … 256 (worker threads), got -1 | vt.nii
lying-writes | phantom under ulimit -f | ulimit -f 64; {js} phantom {w}/lw_phantom.nii | 1 | write failed | lw_phantom.nii
lying-writes | phantom .nii.gz under ulimit -f | ulimit -f 16; {js} phantom {w}/lw_phantom.nii.gz | 1 | write failed | lw_phantom.nii.gz
lying-writes | resample to .nii under ulimit -f | ulimit -f 64; {js} resample {w}/ph.nii.gz {w}/lw_res.nii --voxel-mm 0.625 | 1 | write failed | lw_res.nii
lying-writes | reformat to .mha under ulimit -f | ulimit -f 16; {js} reformat {w}/ph.nii.gz {w}/lw_ref.mha --axes y,x,z | 1 | write failed | lw_ref.mha
lying-writes | voxelize under ulimit -f | ulimit -f 1; {js} voxelize {w}/cube.stl {w}/lw_vox.nii --voxel-mm 0.05 | 1 | write failed | lw_vox.nii
lying-writes | segment --out x.nii under ulimit -f | ulimit -f 64; {js} segment {w}/ph.nii.gz --script {w}/ops.toml --out {w}/lw_seg.nii | 1 | write failed | lw_seg.nii
lying-writes | phantom-joint under ulimit -f | ulimit -f 1; {js} phantom-joint --kind barrel --inclination-deg 40 --deviation-deg 10 --out {w}/lw_pj | 1 | write failed | lw_pj/labels.nii.gz
silent-wrong | NIfTI with short data | {js} resample {w}/short.nii {w}/short_out.nii | 1 | dim: the data is cut short: the header announces | short_out.nii
silent-wrong | NIfTI with corrupt magic | {js} resample {w}/magic.nii {w}/magic_out.nii | 1 | magic: expected "n+1" | magic_out.nii
silent-wrong | resample --voxel-mm 0 | {js} resample {w}/ph.nii.gz {w}/vox0.nii --voxel-mm 0 | 1 | --voxel-mm: expected a finite number in (0, 1000] (mm), got 0 | vox0.nii
silent-wrong | phantom --noise-sigma 1e308 | {js} phantom {w}/noise.nii --noise-sigma 1e308 | 1 | --noise-sigma: expected a finite number in [0, 1e+06] (intensity units), got 1e308 | noise.nii
silent-wrong | slice of an inf volume | {js} slice {w}/inf.nii --plane axial --index 0 --out {w}/inf.png | 1 | voxel (0, 0, 0) holds inf; expected finite values | inf.png
silent-wrong | segment of an inf volume | {js} segment {w}/inf.nii --script {w}/ops_small.toml --out {w}/inf_seg.nii | 1 | voxel (0, 0, 0) holds inf; expected finite values | inf_seg.nii
silent-wrong | phantom X --labels-out X | {js} phantom {w}/same.nii --labels-out {w}/same.nii | 1 | --labels-out: is the same file as the volume OUT | same.nii
silent-wrong | phantom --seed -1 | {js} phantom {w}/seed.nii --seed -1 | 1 | --seed: expected an integer 0 … 9007199254740991 (a seed), got -1 | seed.nii
silent-wrong | phantom-joint --seed -1 | {js} phantom-joint --kind barrel --inclination-deg 40 --deviation-deg 10 --seed -1 --out {w}/pj_seed | 1 | --seed: expected an integer 0 … 9007199254740991 (a seed), got -1 | pj_seed
silent-wrong | simulate --max-steps -5 | {js} simulate {w}/default.toml --out {w}/run_ms --max-steps -5 | 1 | --max-steps: expected an integer 0 … 2147483647, or -1 for all steps, got -5 | run_ms
silent-wrong | resume with state cut mid-word | cp -r {w}/run {w}/run_cut && truncate -s -7 {w}/run_cut/state.txt && {js} simulate {w}/default.toml --out {w}/run_cut --resume --no-report | 1 | state.txt: cut short (no final newline); rerun with --force instead of --resume |
silent-wrong | resume with arbitrary text | cp -r {w}/run {w}/run_txt && echo hello > {w}/run_txt/state.txt && {js} simulate {w}/default.toml --out {w}/run_txt --resume --no-report | 1 | state.txt:1: not a jointsynth run state |
silent-wrong | resume with an edited state | cp -r {w}/run {w}/run_ed && sed -i '2s/ 1 / 0 /' {w}/run_ed/state.txt && {js} simulate {w}/default.toml --out {w}/run_ed --resume --no-report | 1 | checksum mismatch |
silent-wrong | resume with a v1 state says --force | cp -r {w}/run {w}/run_v1 && printf '# jointsynth run state v1\n' > {w}/run_v1/state.txt && {js} simulate {w}/default.toml --out {w}/run_v1 --resume --no-report | 1 | rerun with --force |
silent-wrong | resume of an intact run | cp -r {w}/run {w}/run_ok && {js} simulate {w}/default.toml --out {w}/run_ok --resume --no-report --quiet | 0 | resuming |
studio | second studio on the same port fails | py:studio_second_bind | 0 | |
studio | half-open connections do not stall requests | py:studio_half_open | 0 | |
studio | 40 parallel large slices all served | py:studio_parallel_slices | 0 | |
studio | foreign Origin is named | py:studio_foreign_origin | 0 | |
messages | scene of a directory | {js} scene /tmp | 1 | /tmp: is a directory, not a scene file |
messages | NRRD header error names the field | {js} resample {w}/bad_sizes.nrrd {w}/nrrd_out.nii | 1 | sizes: expected 3 sizes (the dimension), got 2 | nrrd_out.nii
messages | NIfTI header error names the field | {js} resample {w}/bad_dim.nii {w}/dim_out.nii | 1 | dim: dim[1] must be >= 1 | dim_out.nii
messages | slice --out DIR | mkdir -p {w}/slice_dir && {js} slice {w}/ph.nii.gz --plane axial --index 3 --out {w}/slice_dir --force | 1 | is a directory; expected the path of a file |
messages | plot --width -5 leaves no folder | {js} plot {w}/run --width -5 --out {w}/plot_bad | 1 | --width: expected an integer 100 … 8000 (pixels), got -5 | plot_bad
messages | render --size 100000x100000 leaves no folder | {js} render {w}/run --size 100000x100000 --format png --out {w}/frames_bad | 1 | --size: expected an image size within 1..8192 | frames_bad
messages | joint-scene label map with a word for a label | {js} joint-scene --fixed {w}/calc.stl --side right --voxel-mm 1 --moving {w}/ph.nii.gz:talus --out {w}/m_js.toml | 1 | ph.nii.gz:talus', got 'talus' | m_js.toml
messages | joint-scene label map with an empty label list | {js} joint-scene --fixed {w}/calc.stl --side right --voxel-mm 1 --moving {w}/ph.nii.gz: --out {w}/m_js.toml | 1 | ph.nii.gz:', got nothing | m_js.toml
messages | joint-scene label map without labels | {js} joint-scene --fixed {w}/calc.stl --side right --voxel-mm 1 --moving {w}/ph.nii.gz --out {w}/m_js.toml | 1 | is a volume; a label map needs the bone's labels: FILE:LABEL[,LABEL] | m_js.toml
messages | joint-scene label 309 digits | {js} joint-scene --fixed {w}/calc.stl --side right --voxel-mm 1 --moving {w}/ph.nii.gz:1$(printf '0%.0s' $(seq 308)) --out {w}/m_js.toml | 1 | (309 characters) | m_js.toml
messages | NRRD bad type names the value | {js} resample {w}/m_type.nrrd {w}/m_out.nii | 1 | banana | m_out.nii
messages | NRRD raw shorts without endian | {js} resample {w}/m_endian.nrrd {w}/m_out.nii | 1 | endian | m_out.nii
messages | NRRD detached data file missing | {js} resample {w}/m_detached.nhdr {w}/m_out.nii | 1 | nowhere.raw | m_out.nii
messages | NIfTI datatype 999 | {js} resample {w}/m_datatype.nii {w}/m_out.nii | 1 | datatype: expected a NIfTI-1 datatype code | m_out.nii
messages | MetaImage ElementType unknown | {js} resample {w}/m_type.mha {w}/m_out.nii | 1 | ElementType: expected a MetaIO element type | m_out.nii
messages | MetaImage DimSize shorter than NDims | {js} resample {w}/m_dims.mha {w}/m_out.nii | 1 | DimSize: expected 3 sizes (NDims), got 2 | m_out.nii
messages | no ITK object address in a reader error | ! {js} resample {w}/m_kinds.nrrd {w}/m_out.nii 2>&1 | grep -q '(0x' | 0 | | m_out.nii
messages | resample to a doubled extension | {js} resample {w}/ph.nii.gz {w}/m_double.nii.nii | 0 | |
"""

# Cases added with the atomic plots, the numeric option rule, the file-system errors, the in-vivo
# checks, the map cap, names, run-folder hashes and the manifest check. {W} is the cubes' run.
MORE_CASES = r"""
atomic-plots | plot png under ulimit -f | ulimit -f 8; {js} plot {w}/crun --out {w}/lw_plot --format png | 1 | lw_plot/dofs.png: write failed | lw_plot/dofs.png,lw_plot/measures.png
atomic-plots | plot svg under ulimit -f | ulimit -f 4; {js} plot {w}/crun --out {w}/lw_plot_svg --format svg | 1 | lw_plot_svg/dofs.svg: write failed | lw_plot_svg/dofs.svg
atomic-plots | plot png with a 1-block limit | ulimit -f 1; {js} plot {w}/crun --out {w}/lw_plot1 --format png | 1 | write failed | lw_plot1/dofs.png
atomic-plots | render gif under ulimit -f | ulimit -f 2; {js} render {w}/crun --format gif --size 160x120 --out {w}/lw_r.gif | 1 | lw_r.gif | lw_r.gif
atomic-plots | render mp4 under ulimit -f | ulimit -f 2; {js} render {w}/crun --format mp4 --size 160x120 --out {w}/lw_r.mp4 | 1 | lw_r.mp4 | lw_r.mp4
atomic-plots | render png frames under ulimit -f | ulimit -f 4; {js} render {w}/crun --format png --size 320x240 --out {w}/lw_frames | 1 | lw_frames | lw_frames
atomic-plots | simulate report under ulimit -f | ulimit -f 24; {js} simulate {w}/cubes.toml --out {w}/lw_sim --quiet | 1 | write failed | lw_sim/animation.mp4,lw_sim/plots/dofs.png,lw_sim/index.html
atomic-plots | export stl under ulimit -f | ulimit -f 1; {js} export {w}/crun --format stl --out {w}/lw_exp | 1 | write failed |
atomic-plots | compare plots under ulimit -f | ulimit -f 12; {js} compare {w}/cubes.toml --out {w}/lw_cmp | 1 | write failed | lw_cmp/dofs.svg,lw_cmp/measures.svg
atomic-plots | invivo under ulimit -f | ulimit -f 6; {js} invivo {w}/cubes.toml --fixed-kinematics {w}/fixed.csv --moving-kinematics {w}/moving.csv --out {w}/lw_iv | 1 | write failed | lw_iv/dofs.svg,lw_iv/f.svg
atomic-plots | rom heat maps under ulimit -f | ulimit -f 16; {js} rom {w}/cubes.toml --grid horizontal=0:1:0.25 --grid roll=-2:2:2 --out {w}/lw_rom --quiet | 1 | write failed | lw_rom/f.png,lw_rom/f.svg,lw_rom/dofs.png
atomic-plots | --resume removes a killed run's temporaries | cp -r {w}/crun {w}/left_r && touch {w}/left_r/.animation.tmp-99999999-0.mp4 {w}/left_r/plots/.dofs.tmp-99999999-1.svg && {js} simulate {w}/cubes.toml --out {w}/left_r --resume --quiet --no-report | 0 | | left_r/.animation.tmp-99999999-0.mp4,left_r/plots/.dofs.tmp-99999999-1.svg
atomic-plots | --force removes a killed run's temporaries | cp -r {w}/crun {w}/left_f && touch {w}/left_f/.path.tmp-99999999-2.csv && {js} simulate {w}/cubes.toml --out {w}/left_f --force --quiet --no-report | 0 | | left_f/.path.tmp-99999999-2.csv
atomic-plots | rom --force removes a killed map's temporaries | {js} rom {w}/cubes.toml --grid horizontal=0:0.5:0.25 --grid roll=-1:1:1 --out {w}/left_rom --quiet --max-nodes 2 && touch {w}/left_rom/.rom.tmp-99999999-3.csv && {js} rom {w}/cubes.toml --grid horizontal=0:0.5:0.25 --grid roll=-1:1:1 --out {w}/left_rom --quiet --resume | 0 | | left_rom/.rom.tmp-99999999-3.csv
atomic-plots | a live process's temporary is kept | cp -r {w}/crun {w}/left_live && touch {w}/left_live/.x.tmp-$$-0.csv && {js} simulate {w}/cubes.toml --out {w}/left_live --force --quiet --no-report && test -e {w}/left_live/.x.tmp-$$-0.csv && rm {w}/left_live/.x.tmp-$$-0.csv | 0 | |
numbers | rom --threshold nan | {js} rom {w}/cubes.toml --grid horizontal=0:1:0.25 --grid roll=-1:1:1 --threshold nan --out {w}/n_rom | 1 | --threshold: expected a finite number in [1e-06, 1] (a fraction of the best f), got nan | n_rom
numbers | rom --threshold inf | {js} rom {w}/cubes.toml --grid horizontal=0:1:0.25 --grid roll=-1:1:1 --threshold inf --out {w}/n_rom | 1 | got inf, which is not finite | n_rom
numbers | rom --threshold -0.5 | {js} rom {w}/cubes.toml --grid horizontal=0:1:0.25 --grid roll=-1:1:1 --threshold -0.5 --out {w}/n_rom | 1 | --threshold: expected a finite number in [1e-06, 1] | n_rom
numbers | rom --threshold 2 | {js} rom {w}/cubes.toml --grid horizontal=0:1:0.25 --grid roll=-1:1:1 --threshold 2 --out {w}/n_rom | 1 | got 2 | n_rom
numbers | rom --threshold empty | {js} rom {w}/cubes.toml --grid horizontal=0:1:0.25 --grid roll=-1:1:1 --threshold '' --out {w}/n_rom | 1 | got an empty value | n_rom
numbers | rom --threshold text | {js} rom {w}/cubes.toml --grid horizontal=0:1:0.25 --grid roll=-1:1:1 --threshold half --out {w}/n_rom | 1 | got 'half', which is not a number | n_rom
numbers | rom --threshold 1e400 | {js} rom {w}/cubes.toml --grid horizontal=0:1:0.25 --grid roll=-1:1:1 --threshold 1e400 --out {w}/n_rom | 1 | which is not finite | n_rom
numbers | rom --max-nodes -5 | {js} rom {w}/cubes.toml --grid horizontal=0:1:0.25 --grid roll=-1:1:1 --max-nodes -5 --out {w}/n_rom | 1 | --max-nodes: expected an integer 0 … 2147483647, or -1 for all nodes, got -5 | n_rom
numbers | rom --max-nodes 2.5 | {js} rom {w}/cubes.toml --grid horizontal=0:1:0.25 --grid roll=-1:1:1 --max-nodes 2.5 --out {w}/n_rom | 1 | which is not a whole number | n_rom
numbers | rom --max-nodes 1e3 | {js} rom {w}/cubes.toml --grid horizontal=0:1:0.25 --grid roll=-1:1:1 --max-nodes 1e3 --out {w}/n_rom | 1 | which is not a whole number | n_rom
numbers | rom --max-nodes -1 means all | {js} rom {w}/cubes.toml --grid horizontal=0:0.5:0.25 --grid roll=-1:1:1 --max-nodes -1 --out {w}/n_rom_all --quiet | 0 | |
numbers | bench --steps -5 | {js} bench {w}/cubes.toml --steps -5 | 1 | --steps: expected an integer 0 … 2147483647, or -1 for all steps, got -5 |
numbers | bench --steps nan | {js} bench {w}/cubes.toml --steps nan | 1 | --steps: expected an integer | 
numbers | simulate --max-steps -2 | {js} simulate {w}/cubes.toml --out {w}/n_sim --max-steps -2 | 1 | --max-steps: expected an integer 0 … 2147483647, or -1 for all steps, got -2 | n_sim
numbers | simulate --max-steps 1.5 | {js} simulate {w}/cubes.toml --out {w}/n_sim --max-steps 1.5 | 1 | not a whole number | n_sim
numbers | simulate --max-steps 309 digits | {js} simulate {w}/cubes.toml --out {w}/n_sim --max-steps 1$(printf '0%.0s' $(seq 308)) | 1 | (309 characters) | n_sim
numbers | simulate --threads empty | {js} simulate {w}/cubes.toml --out {w}/n_sim --threads '' | 1 | --threads: expected an integer 1 … 256 (worker threads), got an empty value | n_sim
numbers | simulate --threads nan | {js} simulate {w}/cubes.toml --out {w}/n_sim --threads nan | 1 | --threads: expected an integer 1 … 256 (worker threads), got nan | n_sim
numbers | simulate --threads 1e9 | {js} simulate {w}/cubes.toml --out {w}/n_sim --threads 1e9 | 1 | not a whole number | n_sim
numbers | simulate --threads 0x10 | {js} simulate {w}/cubes.toml --out {w}/n_sim --threads 0x10 | 1 | not a whole number | n_sim
numbers | simulate --threads ' 4' | {js} simulate {w}/cubes.toml --out {w}/n_sim --threads ' 4' | 1 | which is not a number | n_sim
numbers | rom --threads 257 | {js} rom {w}/cubes.toml --grid horizontal=0:1:0.25 --grid roll=-1:1:1 --threads 257 --out {w}/n_rom | 1 | --threads: expected an integer 1 … 256 (worker threads), got 257 | n_rom
numbers | invivo --threads -3 | {js} invivo {w}/cubes.toml --fixed-kinematics {w}/fixed.csv --moving-kinematics {w}/moving.csv --threads -3 --out {w}/n_iv | 1 | got -3 | n_iv
numbers | bench --threads 0 | {js} bench {w}/cubes.toml --threads 0 | 1 | --threads: expected an integer 1 … 256 |
numbers | validate --threads empty | {js} validate --threads '' | 1 | got an empty value |
numbers | compare --threads nan | {js} compare {w}/cubes.toml --out {w}/n_cmp --threads nan | 1 | got nan | n_cmp
numbers | render --threads 1e999 | {js} render {w}/crun --threads 1e999 --format gif --out {w}/n_r.gif | 1 | not finite | n_r.gif
numbers | render --fps 0 | {js} render {w}/crun --fps 0 --format gif --out {w}/n_r.gif | 1 | --fps: expected an integer 1 … 120 (frames per second), got 0 | n_r.gif
numbers | render --fps nan | {js} render {w}/crun --fps nan --format gif --out {w}/n_r.gif | 1 | --fps: expected an integer 1 … 120 | n_r.gif
numbers | render --msaa -1 | {js} render {w}/crun --msaa -1 --format gif --out {w}/n_r.gif | 1 | --msaa: expected an integer 0 … 16 (samples per pixel), got -1 | n_r.gif
numbers | export --density-kg-m3 nan | {js} export {w}/crun --format opensim --density-kg-m3 nan --out {w}/n_osim | 1 | --density-kg-m3: expected a finite number in (0, 1e+05] (kg/m3), got nan | n_osim
numbers | export --density-kg-m3 0 | {js} export {w}/crun --format opensim --density-kg-m3 0 --out {w}/n_osim | 1 | --density-kg-m3: expected a finite number in (0, 1e+05] (kg/m3), got 0 | n_osim
numbers | plot --width nan | {js} plot {w}/crun --width nan --out {w}/n_plot | 1 | --width: expected an integer 100 … 8000 (pixels), got nan | n_plot
numbers | plot --height 1e400 | {js} plot {w}/crun --height 1e400 --out {w}/n_plot | 1 | --height: expected an integer 100 … 8000 | n_plot
numbers | slice --index -1 | {js} slice {w}/ph.nii.gz --plane axial --index -1 --out {w}/n_s.png | 1 | --index: expected an integer 0 … 65535 (a voxel index), got -1 | n_s.png
numbers | slice --index nan | {js} slice {w}/ph.nii.gz --plane axial --index nan --out {w}/n_s.png | 1 | --index: expected an integer | n_s.png
numbers | slice --width 0 | {js} slice {w}/ph.nii.gz --plane axial --index 3 --width 0 --out {w}/n_s.png | 1 | --width: expected an integer 1 … 8192 (pixels), got 0 | n_s.png
numbers | studio --port -1 | {js} studio {w}/ph.nii.gz --port -1 --out {w}/n_st.seg.nrrd | 1 | --port: expected an integer 0 … 65535 (a TCP port), got -1 |
numbers | studio --port 70000 | {js} studio {w}/ph.nii.gz --port 70000 --out {w}/n_st.seg.nrrd | 1 | --port: expected an integer 0 … 65535 | 
numbers | phantom --noise-sigma nan | {js} phantom {w}/n_ph.nii --noise-sigma nan | 1 | --noise-sigma: expected a finite number in [0, 1e+06] (intensity units), got nan | n_ph.nii
numbers | phantom --noise-sigma -1 | {js} phantom {w}/n_ph.nii --noise-sigma -1 | 1 | --noise-sigma: expected a finite number in [0, 1e+06] | n_ph.nii
numbers | phantom --seed 1.5 | {js} phantom {w}/n_ph.nii --seed 1.5 | 1 | --seed: expected an integer 0 … 9007199254740991 (a seed), got 1.5, which is not a whole number | n_ph.nii
numbers | phantom-joint --inclination-deg nan | {js} phantom-joint --kind barrel --inclination-deg nan --deviation-deg 10 --out {w}/n_pj | 1 | --inclination-deg: expected a finite number in [10, 80] (degrees), got nan | n_pj
numbers | phantom-joint --deviation-deg 90 | {js} phantom-joint --kind barrel --inclination-deg 40 --deviation-deg 90 --out {w}/n_pj | 1 | --deviation-deg: expected a finite number in [-80, 80] | n_pj
numbers | phantom-joint --voxel-mm 0 | {js} phantom-joint --kind barrel --inclination-deg 40 --deviation-deg 10 --voxel-mm 0 --out {w}/n_pj | 1 | --voxel-mm: expected a finite number in (0, 1000] (mm), got 0 | n_pj
numbers | phantom-joint --lattice-rotation-deg inf | {js} phantom-joint --kind barrel --inclination-deg 40 --deviation-deg 10 --lattice-rotation-deg inf --out {w}/n_pj | 1 | --lattice-rotation-deg: expected a finite number in [-360, 360] | n_pj
numbers | voxelize --voxel-mm nan | {js} voxelize {w}/cube.stl {w}/n_v.nii --voxel-mm nan | 1 | --voxel-mm: expected a finite number in (0, 1000] (mm), got nan | n_v.nii
numbers | voxelize --voxel-mm -1 | {js} voxelize {w}/cube.stl {w}/n_v.nii --voxel-mm -1 | 1 | --voxel-mm: expected a finite number in (0, 1000] | n_v.nii
numbers | voxelize --scale 0 | {js} voxelize {w}/cube.stl {w}/n_v.nii --voxel-mm 1 --scale 0 | 1 | --scale: expected a finite number in (0, 1e+06] | n_v.nii
numbers | resample --voxel-mm inf | {js} resample {w}/ph.nii.gz {w}/n_res.nii --voxel-mm inf | 1 | --voxel-mm: expected a finite number in (0, 1000] (mm), got inf, which is not finite | n_res.nii
numbers | joint-scene --voxel-mm nan | {js} joint-scene --fixed {w}/calc.stl --moving {w}/talus.stl --side right --voxel-mm nan --out {w}/n_js.toml | 1 | --voxel-mm: expected a finite number in (0, 1000] | n_js.toml
numbers | joint-scene --from nan | {js} joint-scene --fixed {w}/calc.stl --moving {w}/talus.stl --side right --voxel-mm 1 --from nan --out {w}/n_js.toml | 1 | --from: expected a finite number in [-1000, 1000] | n_js.toml
numbers | joint-scene --by 1e400 | {js} joint-scene --fixed {w}/calc.stl --moving {w}/talus.stl --side right --voxel-mm 1 --by 1e400 --out {w}/n_js.toml | 1 | --by: expected a finite number in [-1000, 1000] | n_js.toml
filesystem | simulate --out a symlink to itself | {js} simulate {w}/cubes.toml --out {w}/loop --quiet | 1 | loop: is a symbolic link that loops (it points to itself) |
filesystem | simulate --out a dangling symlink | {js} simulate {w}/cubes.toml --out {w}/dangling --quiet | 1 | dangling: is a dangling symbolic link (to 'nowhere/at/all', which does not exist) |
filesystem | simulate --out a file | {js} simulate {w}/cubes.toml --out {w}/a_file --quiet | 1 | a_file: exists and is not a folder |
filesystem | simulate --out under a file | {js} simulate {w}/cubes.toml --out {w}/a_file/run --quiet | 1 | a_file/run |
filesystem | rom --out a symlink to itself | {js} rom {w}/cubes.toml --grid horizontal=0:1:0.25 --grid roll=-1:1:1 --out {w}/loop --quiet | 1 | loop: is a symbolic link that loops |
filesystem | invivo --out a dangling symlink | {js} invivo {w}/cubes.toml --fixed-kinematics {w}/fixed.csv --moving-kinematics {w}/moving.csv --out {w}/dangling | 1 | dangling: is a dangling symbolic link |
filesystem | compare --out a symlink to itself | {js} compare {w}/cubes.toml --out {w}/loop | 1 | loop |
filesystem | export --out a symlink to itself | {js} export {w}/crun --format stl --out {w}/loop | 1 | loop: is a symbolic link that loops |
filesystem | plot --out a symlink to itself | {js} plot {w}/crun --out {w}/loop | 1 | loop |
filesystem | render --out into a symlink loop | {js} render {w}/crun --format gif --size 160x120 --out {w}/loop/a.gif | 1 | loop |
filesystem | phantom-joint --out a symlink to itself | {js} phantom-joint --kind barrel --inclination-deg 40 --deviation-deg 10 --voxel-mm 1 --out {w}/loop | 1 | loop: is a symbolic link that loops |
filesystem | simulate scene is a symlink loop | {js} simulate {w}/loop --out {w}/fs_run | 1 | loop | fs_run
filesystem | resume a run folder that is a symlink loop | {js} simulate {w}/cubes.toml --out {w}/loop --resume | 1 | loop |
invivo | frames in reverse order | {js} invivo {w}/cubes.toml --fixed-kinematics {w}/fixed.csv --moving-kinematics {w}/moving_rev.csv --out {w}/iv_rev | 1 | moving_rev.csv:3: frame: frame 4 after frame 5; expected increasing frame numbers, each once | iv_rev
invivo | a duplicated frame | {js} invivo {w}/cubes.toml --fixed-kinematics {w}/fixed.csv --moving-kinematics {w}/moving_dup.csv --out {w}/iv_dup | 1 | moving_dup.csv:4: frame: frame 2 after frame 2 | iv_dup
invivo | a fractional frame | {js} invivo {w}/cubes.toml --fixed-kinematics {w}/fixed.csv --moving-kinematics {w}/moving_frac.csv --out {w}/iv_frac | 1 | moving_frac.csv:3: frame: expected a whole frame number >= 0, got '2.5' | iv_frac
invivo | a negative frame | {js} invivo {w}/cubes.toml --fixed-kinematics {w}/fixed.csv --moving-kinematics {w}/moving_neg.csv --out {w}/iv_neg | 1 | moving_neg.csv:2: frame: expected a whole frame number | iv_neg
invivo | other frames than the fixed file's | {js} invivo {w}/cubes.toml --fixed-kinematics {w}/fixed.csv --moving-kinematics {w}/moving_other.csv --out {w}/iv_oth | 1 | moving_other.csv:2: frame: frame 2 here, but frame 1 on line 2 of the fixed body's | iv_oth
invivo | unequal frame counts | {js} invivo {w}/cubes.toml --fixed-kinematics {w}/fixed.csv --moving-kinematics {w}/moving_short.csv --out {w}/iv_short | 1 | moving_short.csv:5: frames: 4 frames, but the fixed body's | iv_short
invivo | a translation of 1e300 | {js} invivo {w}/cubes.toml --fixed-kinematics {w}/fixed.csv --moving-kinematics {w}/moving_huge.csv --out {w}/iv_huge | 1 | moving_huge.csv:2: m03: a translation of 1e+300 mm is more than 100000 mm (100 m) from the lab's origin | iv_huge
invivo | the talus 2 m from the calcaneus | {js} invivo {w}/cubes.toml --fixed-kinematics {w}/fixed.csv --moving-kinematics {w}/moving_far.csv --out {w}/iv_far | 1 | moving_far.csv:2: m03: frame 1: the moving bone is 2000 mm from the fixed bone | iv_far
invivo | another subject's kinematics | {js} invivo {w}/cubes.toml --fixed-kinematics {w}/fixed.csv --moving-kinematics {w}/moving_mismatch.csv --out {w}/iv_mis | 1 | moving_mismatch.csv: the measured upper lies on average 50.0 mm and 0.0 deg from its scanned pose | iv_mis
invivo | --allow-far compares anyway | {js} invivo {w}/cubes.toml --fixed-kinematics {w}/fixed.csv --moving-kinematics {w}/moving_mismatch.csv --out {w}/iv_allow --allow-far | 0 | |
invivo | no feasible prediction is the worst case | {js} invivo {w}/cubes.toml --fixed-kinematics {w}/fixed.csv --moving-kinematics {w}/moving_apart.csv --out {w}/iv_apart && python3 -c "import json,sys; j=json.load(open('{w}/iv_apart/invivo.json')); m=j['model']; w=j['worst_case']; sys.exit(0 if m['frames_without_prediction']==5 and m['rotation_rmse_deg']==180 and m['translation_rmse_mm']==w['translation_mm']>0 else 1)" | 0 | |
invivo | a byte order mark is read | {js} invivo {w}/cubes.toml --fixed-kinematics {w}/fixed.csv --moving-kinematics {w}/moving_bom.csv --out {w}/iv_bom | 0 | |
invivo | a CSV header without frame | {js} invivo {w}/cubes.toml --fixed-kinematics {w}/fixed.csv --moving-kinematics {w}/moving_noframe.csv --out {w}/iv_nof | 1 | moving_noframe.csv:1: columns: expected the CSV header frame,m00 | iv_nof
rom-cap | a million nodes refused | {js} rom {w}/cubes.toml --grid horizontal=0:1:0.001 --grid roll=-50:50:0.1 --out {w}/cap_rom | 1 | the two --grid axes make 1001 x 1001 = 1002001 nodes, more than the cap of 100000 | cap_rom
rom-cap | 10^8 nodes refused | {js} rom {w}/cubes.toml --grid horizontal=0:10:0.001 --grid roll=-50:50:0.01 --out {w}/cap_rom | 1 | more than the cap of 100000 | cap_rom
rom-cap | the cap is in --help | {js} rom --help | grep -q 'at most 100000 nodes' | 0 | |
rom-cap | a map's state is of constant size | {js} rom {w}/cubes.toml --grid horizontal=0:1:0.25 --grid roll=-2:2:1 --out {w}/cap_small --quiet --max-nodes 12 && a=$(stat -c %s {w}/cap_small/state.txt) && {js} rom {w}/cubes.toml --grid horizontal=0:1:0.25 --grid roll=-2:2:1 --out {w}/cap_small --quiet --resume && test $a = $(stat -c %s {w}/cap_small/state.txt) | 0 | |
rom-cap | a resumed map equals a whole one | {js} rom {w}/cubes.toml --grid horizontal=0:1:0.25 --grid roll=-2:2:1 --out {w}/cap_whole --quiet && cut -d, -f1-20,22 {w}/cap_whole/rom.csv > {w}/cap_a.txt && cut -d, -f1-20,22 {w}/cap_small/rom.csv > {w}/cap_b.txt && cmp {w}/cap_a.txt {w}/cap_b.txt | 0 | |
rom-cap | a journal cut by a kill is repaired on resume | {js} rom {w}/cubes.toml --grid horizontal=0:1:0.25 --grid roll=-2:2:1 --out {w}/cap_cut --quiet --max-nodes 4 && printf '0x1p+0 1 0x1' >> {w}/cap_cut/state_nodes.txt && {js} rom {w}/cubes.toml --grid horizontal=0:1:0.25 --grid roll=-2:2:1 --out {w}/cap_cut --quiet --resume && cut -d, -f1-20,22 {w}/cap_cut/rom.csv | cmp - {w}/cap_a.txt | 0 | |
rom-cap | an edited journal is refused | cp -r {w}/cap_small {w}/cap_ed && sed -i '2s/ 1 / 0 /' {w}/cap_ed/state_nodes.txt && {js} rom {w}/cubes.toml --grid horizontal=0:1:0.25 --grid roll=-2:2:1 --out {w}/cap_ed --quiet --resume | 1 | state_nodes.txt: its nodes do not hash as state.txt says |
names | joint-scene --moving-name with a newline | {js} joint-scene --fixed {w}/calc.stl --moving {w}/talus.stl --side right --voxel-mm 1 --moving-name "$(printf 'tal\nus = 1')" --out {w}/nm.toml | 1 | --moving-name: expected a name without control characters (newline, tab, ...), got "tal\nus = 1" | nm.toml
names | joint-scene --fixed-name with a tab | {js} joint-scene --fixed {w}/calc.stl --moving {w}/talus.stl --side right --voxel-mm 1 --fixed-name "$(printf 'a\tb')" --out {w}/nm.toml | 1 | --fixed-name: expected a name without control characters | nm.toml
names | joint-scene --moving-name of 200 bytes | {js} joint-scene --fixed {w}/calc.stl --moving {w}/talus.stl --side right --voxel-mm 1 --moving-name $(printf 'x%.0s' $(seq 200)) --out {w}/nm.toml | 1 | --moving-name: expected a name of at most 128 bytes, got 200 | nm.toml
names | joint-scene with quotes and a hash in the name loads back | {js} joint-scene --fixed {w}/calc.stl --moving {w}/talus.stl --side right --voxel-mm 1 --moving-name 'ta"l#us' --out {w}/nm_ok.toml && {js} scene {w}/nm_ok.toml --json | grep -q 'ta\\"l#us' | 0 | |
names | a scene body name with a control character | {js} scene {w}/cubes_ctrl_name.toml | 1 | body[1].name: expected a name without control characters |
run-folders | export of a run whose scene.toml was swapped | cp -r {w}/crun {w}/rf_swap && {js} scene {w}/cubes_other.toml --print > {w}/rf_swap/scene.toml && {js} export {w}/rf_swap --format stl --out {w}/rf_exp | 1 | rf_swap/scene.toml: differs from the file this run wrote | rf_exp
run-folders | render of a run whose scene.toml was swapped | {js} render {w}/rf_swap --format gif --size 160x120 --out {w}/rf_r.gif | 1 | rf_swap/scene.toml: differs from the file this run wrote | rf_r.gif
run-folders | plot of a run whose scene.toml was swapped | {js} plot {w}/rf_swap --out {w}/rf_plot | 1 | rf_swap/scene.toml: differs | rf_plot
run-folders | plot --vs a swapped run | {js} plot {w}/crun --vs {w}/rf_swap --out {w}/rf_plot | 1 | rf_swap/scene.toml: differs | rf_plot
run-folders | export of an edited transforms.csv | cp -r {w}/crun {w}/rf_ed && sed -i '2s/,1,/,0.9,/' {w}/rf_ed/transforms.csv && {js} export {w}/rf_ed --format stl --out {w}/rf_exp | 1 | rf_ed/transforms.csv: differs from the file this run wrote | rf_exp
run-folders | export of a duplicated transforms row | cp -r {w}/crun {w}/rf_dup && tail -1 {w}/rf_dup/transforms.csv >> {w}/rf_dup/transforms.csv && {js} export {w}/rf_dup --format stl --out {w}/rf_exp | 1 | rf_dup/transforms.csv: differs | rf_exp
run-folders | export of a header-only transforms.csv | cp -r {w}/crun {w}/rf_hdr && head -1 {w}/crun/transforms.csv > {w}/rf_hdr/transforms.csv && {js} export {w}/rf_hdr --format stl --out {w}/rf_exp | 1 | rf_hdr/transforms.csv: differs | rf_exp
run-folders | plot of an edited path.csv | cp -r {w}/crun {w}/rf_path && sed -i '3s/^0.25,/0.3,/' {w}/rf_path/path.csv && {js} plot {w}/rf_path --out {w}/rf_plot | 1 | rf_path/path.csv: differs | rf_plot
run-folders | export without run.json | cp -r {w}/crun {w}/rf_nojson && rm {w}/rf_nojson/run.json && {js} export {w}/rf_nojson --format stl --out {w}/rf_exp | 1 | rf_nojson/run.json | rf_exp
run-folders | a duplicated transforms row is refused by the reader too | cp -r {w}/crun {w}/rf_dup2 && tail -1 {w}/rf_dup2/transforms.csv >> {w}/rf_dup2/transforms.csv && python3 -c "import json; p='{w}/rf_dup2/run.json'; j=json.load(open(p)); del j['files']; json.dump(j, open(p, 'w'))" && {js} export {w}/rf_dup2 --format stl --out {w}/rf_exp | 1 | transforms.csv:7: step: step 1 after 1; expected each step once, in the path's order | rf_exp
run-folders | an intact run exports | {js} export {w}/crun --format stl --out {w}/rf_ok | 0 | |
manifest | subject '.' refused up front | cd {w} && snakemake -s {src}/tools/workflow/Snakefile -n --cores 1 --config manifest=m_dot.csv jointsynth={js} 2>&1 | grep -q 'm_dot.csv:2: subject: expected 1 to 64 letters' | 0 | |
manifest | subject '..' refused up front | cd {w} && snakemake -s {src}/tools/workflow/Snakefile -n --cores 1 --config manifest=m_dotdot.csv jointsynth={js} 2>&1 | grep -q 'm_dotdot.csv:2: subject:' | 0 | |
manifest | a missing bone refused up front | cd {w} && snakemake -s {src}/tools/workflow/Snakefile -n --cores 1 --config manifest=m_missing.csv jointsynth={js} 2>&1 | grep -q 'm_missing.csv:2: fixed: the bone .*missing.stl does not exist' | 0 | |
manifest | a duplicated subject refused up front | cd {w} && snakemake -s {src}/tools/workflow/Snakefile -n --cores 1 --config manifest=m_dup.csv jointsynth={js} 2>&1 | grep -q 'm_dup.csv:3: subject: a appears twice (first on line 2)' | 0 | |
manifest | a bad side refused up front | cd {w} && snakemake -s {src}/tools/workflow/Snakefile -n --cores 1 --config manifest=m_side.csv jointsynth={js} 2>&1 | grep -q "m_side.csv:2: side: expected right or left, got 'up'" | 0 | |
manifest | an unknown column refused up front | cd {w} && snakemake -s {src}/tools/workflow/Snakefile -n --cores 1 --config manifest=m_cols.csv jointsynth={js} 2>&1 | grep -q "m_cols.csv:1: columns: unknown column 'colour'" | 0 | |
manifest | one kinematics file of two | cd {w} && snakemake -s {src}/tools/workflow/Snakefile -n --cores 1 --config manifest=m_kin.csv jointsynth={js} 2>&1 | grep -q 'm_kin.csv:2: moving_kinematics: give both kinematics files or neither' | 0 | |
manifest | a bad label | cd {w} && snakemake -s {src}/tools/workflow/Snakefile -n --cores 1 --config manifest=m_label.csv jointsynth={js} 2>&1 | grep -q "m_label.csv:2: fixed: label 'x'" | 0 | |
manifest | config rom_threshold .nan refused up front | cd {w} && printf 'rom_threshold: .nan\n' > {w}/c_nan.yaml && snakemake -s {src}/tools/workflow/Snakefile -n --cores 1 --configfile {w}/c_nan.yaml --config manifest=m_good.csv jointsynth={js} 2>&1 | grep -q 'config: rom_threshold: expected a finite number in (0, 1], got nan' | 0 | |
manifest | config threads -1 refused up front | cd {w} && snakemake -s {src}/tools/workflow/Snakefile -n --cores 1 --config manifest=m_good.csv jointsynth={js} threads=-1 2>&1 | grep -q 'config: threads: expected a whole number 1 to 256' | 0 | |
manifest | a good manifest plans its jobs | cd {w} && snakemake -s {src}/tools/workflow/Snakefile -n --cores 1 --config manifest=m_good.csv jointsynth={js} 2>&1 | grep -q 'simulate' | 0 | |
"""

TIMEOUT_S = 120


def parse_cases():
    """Fields are separated by " | "; the command may itself hold " | " (a shell pipe), so the
    exit code is found as the last field, from the right, that is an integer."""
    cases = []
    for line in (CASES.strip() + "\n" + MORE_CASES.strip()).splitlines():
        line = line.rstrip()
        if line.endswith(" |"):
            line += " "
        parts = [p.strip() for p in (line + " ").split(" | ")]
        code_at = max(i for i in range(3, len(parts)) if parts[i].lstrip("-").isdigit())
        # After the code: the fragment and the paths, split on every "|" (an empty fragment is "| |").
        tail = [t.strip() for t in " | ".join(parts[code_at + 1:]).split("|")] + ["", ""]
        cases.append(dict(category=parts[0], name=parts[1], command=" | ".join(parts[2:code_at]),
                          code=int(parts[code_at]), fragment=tail[0].strip(),
                          absent=[a for a in tail[1].split(",") if a.strip()]))
    return cases


# ---------------------------------------------------------------------------------------------------
# Fixtures.

def nifti_bytes(dims, values, pixdim=(1.0, 1.0, 1.0), qoffset=(0.0, 0.0, 0.0), magic=b"n+1\0", dim1=None):
    """A float32 NIfTI-1 single file written from the header layout (nifti1.h)."""
    h = bytearray(352)
    struct.pack_into("<i", h, 0, 348)
    d = [3, dims[0] if dim1 is None else dim1, dims[1], dims[2], 1, 1, 1, 1]
    struct.pack_into("<8h", h, 40, *d)
    struct.pack_into("<hh", h, 70, 16, 32)  # float32
    struct.pack_into("<8f", h, 76, 1.0, pixdim[0], pixdim[1], pixdim[2], 1, 1, 1, 1)
    struct.pack_into("<f", h, 108, 352.0)
    struct.pack_into("<f", h, 112, 1.0)
    h[123] = 2
    struct.pack_into("<hh", h, 252, 1, 0)  # qform_code 1
    struct.pack_into("<6f", h, 256, 0, 0, 0, *qoffset)
    h[344:348] = magic
    return bytes(h) + struct.pack("<%df" % len(values), *values)


def make_fixtures(js, w, scenes):
    def write(name, text, mode="w"):
        with open(os.path.join(w, name), mode) as f:
            f.write(text)

    base = open(os.path.join(scenes, "cube_over_sphere.toml")).read()
    default = base.replace('method = "thesis"\n', "").replace("to = 12.0", "to = 1.6")
    write("default.toml", default)
    # The moving body's shape line, replaced by the bombs.
    moving_shape = None
    for line in default.splitlines():
        if line.strip().startswith("shape") and "box" in line:
            moving_shape = line
    if moving_shape is None:
        raise SystemExit("campaign: cube_over_sphere.toml has no box shape line")

    def with_shape(text):
        return default.replace(moving_shape, text)

    write("bomb_box.toml", with_shape("shape = { box = [100000, 100000, 100000] }"))
    write("bomb_box3000.toml", with_shape("shape = { box = [3000, 3000, 3000] }"))
    write("bomb_box1000.toml", with_shape("shape = { box = [1000, 1000, 1000] }"))
    write("bomb_sphere.toml", with_shape("shape = { sphere = 1e12 }"))
    write("bomb_lattice.toml", with_shape(moving_shape + "\nlattice = [2000000, 2000000, 2000000]"))
    write("lattice_ct.toml", with_shape(moving_shape + "\nlattice = [512, 512, 400]"))
    no_grid = default[:default.index("[exhaustive]")] if "[exhaustive]" in default else default
    write("bomb_grid.toml", no_grid + "\n[exhaustive]\nroll = { min = -5, max = 5, samples = 1000000 }\n"
          "yaw = { min = -5, max = 5, samples = 1000000 }\n")
    write("grid_1e5.toml", no_grid + "\n[exhaustive]\nroll = { min = -5, max = 5, samples = 100 }\n"
          "yaw = { min = -5, max = 5, samples = 1000 }\n")

    def strip_key(text, key):
        return "\n".join(l for l in text.splitlines() if not l.strip().startswith(key + " ")) + "\n"

    d0 = strip_key(strip_key(strip_key(default, "accuracy_mm"), "maximum_mm"), "step_mm")
    cv = (lambda lines: d0.replace("[contact_volume]", "[contact_volume]\n" + lines, 1)
          if "[contact_volume]" in d0 else d0 + "\n[contact_volume]\n" + lines)
    write("accuracy.toml", cv("accuracy_mm = 1e-300\n"))
    write("maximum.toml", cv("maximum_mm = 1e9\n"))
    write("step.toml", cv("step_mm = -1e-9\n"))
    write("steps.toml", cv("step_mm = -1e-4\nmaximum_mm = 1000\n"))
    write("big.toml", default + "# " + "x" * (1 << 20) + "\n")
    os.mkfifo(os.path.join(w, "fifo.toml"))
    os.symlink("/dev/zero", os.path.join(w, "zero.stl"))

    # Volumes.
    r = subprocess.run([js, "phantom", os.path.join(w, "ph.nii.gz")], capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit("campaign: fixture phantom failed: " + r.stderr)
    vals = [float(v % 7) for v in range(4 * 3 * 2)]
    write("nan.nii", nifti_bytes((4, 3, 2), vals, pixdim=(float("nan"), 1, 1)), "wb")
    write("inf_origin.nii", nifti_bytes((4, 3, 2), vals, qoffset=(float("inf"), 0, 0)), "wb")
    write("short.nii", nifti_bytes((4, 3, 2), vals)[:-10], "wb")
    write("magic.nii", nifti_bytes((4, 3, 2), vals, magic=b"xyz\0"), "wb")
    write("bad_dim.nii", nifti_bytes((4, 3, 2), vals, dim1=-4), "wb")
    write("inf.nii", nifti_bytes((4, 3, 2), [float("inf")] + vals[1:]), "wb")
    write("v.raw", struct.pack("<24f", *vals), "wb")
    write("nan.mhd", "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
          "ElementSpacing = nan 1 1\nDimSize = 4 3 2\nElementType = MET_FLOAT\nElementDataFile = v.raw\n")
    head = "NRRD0004\ndimension: 3\nsizes: 2 2 2\n"
    write("m_type.nrrd", head + "type: banana\nencoding: raw\n\n" + "\0" * 16)
    write("m_endian.nrrd", head + "type: short\nencoding: raw\n\n" + "\0" * 16)
    write("m_kinds.nrrd", head + "type: uchar\nkinds: domain domain banana\nencoding: raw\n\n" + "\0" * 8)
    write("m_detached.nhdr", head + "type: uchar\nencoding: raw\ndata file: nowhere.raw\n")
    write("m_datatype.nii", nifti_bytes((4, 3, 2), vals)[:70] + struct.pack("<h", 999) + nifti_bytes((4, 3, 2), vals)[72:], "wb")
    mha = "ObjectType = Image\nNDims = 3\n"
    write("m_type.mha", mha + "DimSize = 2 2 2\nElementType = MET_BANANA\nElementDataFile = LOCAL\n" + "\0" * 8)
    write("m_dims.mha", mha + "DimSize = 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n" + "\0" * 8)
    write("bad_sizes.nrrd", "NRRD0004\ntype: float\ndimension: 3\nsizes: 4 3\nencoding: raw\n\n" + "\0" * 96)
    write("ops_small.toml", 'version = 1\n[[op]]\ntool = "paint"\nplane = "axial"\nseed = [1, 1, 0]\nstructure = 1\n')
    write("ops.toml", 'version = 1\n[[op]]\ntool = "paint"\nplane = "axial"\nseed = [60, 60, 20]\nstructure = 1\n')
    # A closed cube mesh (ASCII STL, 12 triangles), 10 mm.
    v = [(x, y, z) for x in (0, 10) for y in (0, 10) for z in (0, 10)]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    stl = "solid cube\n"
    for a, b, c, d in quads:
        for t in ((a, b, c), (a, c, d)):
            stl += " facet normal 0 0 0\n  outer loop\n"
            for i in t:
                stl += "   vertex %g %g %g\n" % v[i]
            stl += "  endloop\n endfacet\n"
    write("cube.stl", stl + "endsolid cube\n")
    make_more_fixtures(js, w, scenes, write)


def kinematics_csv(rows, frames=None):
    """A kinematics CSV: one row-major 4x4 per frame, each a translation (x, y, z) mm."""
    out = "frame," + ",".join("m%d%d" % (r, c) for r in range(4) for c in range(4)) + "\n"
    for k, (x, y, z) in enumerate(rows):
        label = frames[k] if frames else str(k + 1)
        out += "%s,1,0,0,%r,0,1,0,%r,0,0,1,%r,0,0,0,1\n" % (label, x, y, z)
    return out


def make_more_fixtures(js, w, scenes, write):
    """The fixtures of the cases that use the two unit cubes (quick) and a finished run of them."""
    cubes = open(os.path.join(scenes, "two_cubes.toml")).read()
    write("cubes.toml", cubes)
    write("cubes_other.toml", cubes.replace("to = 1.0", "to = 0.75"))
    write("fixed.csv", kinematics_csv([(0, 0, 0)] * 5))
    write("moving.csv", kinematics_csv([(0.1 * k, 3.0, 0) for k in range(5)]))
    write("moving_rev.csv", kinematics_csv([(0.1 * k, 3.0, 0) for k in range(5)], ["5", "4", "3", "2", "1"]))
    write("moving_dup.csv", kinematics_csv([(0.1 * k, 3.0, 0) for k in range(5)], ["1", "2", "2", "3", "4"]))
    write("moving_frac.csv", kinematics_csv([(0.1 * k, 3.0, 0) for k in range(5)], ["1", "2.5", "3", "4", "5"]))
    write("moving_neg.csv", kinematics_csv([(0.1 * k, 3.0, 0) for k in range(5)], ["-1", "2", "3", "4", "5"]))
    write("moving_other.csv", kinematics_csv([(0.1 * k, 3.0, 0) for k in range(5)], ["2", "3", "4", "5", "6"]))
    write("moving_huge.csv", kinematics_csv([(1e300, 3.0, 0)] + [(0.1 * k, 3.0, 0) for k in range(1, 5)]))
    write("moving_far.csv", kinematics_csv([(2000.0, 3.0, 0)] + [(0.1 * k, 3.0, 0) for k in range(1, 5)]))
    write("moving_mismatch.csv", kinematics_csv([(0.1 * k, 50.0, 0) for k in range(5)]))
    write("moving_apart.csv", kinematics_csv([(6.0 + 0.1 * k, 3.0, 0) for k in range(5)]))
    write("moving_bom.csv", "\ufeff" + kinematics_csv([(0.1 * k, 3.0, 0) for k in range(5)]))
    write("moving_noframe.csv", kinematics_csv([(0.1 * k, 3.0, 0) for k in range(5)]).replace("frame,", "step,", 1))
    write("moving_short.csv", kinematics_csv([(0.1 * k, 3.0, 0) for k in range(4)]))
    body_ctrl = cubes.replace('name = "upper"', 'name = "up\\u0007per"')
    write("cubes_ctrl_name.toml", body_ctrl)
    # A finished run of the cubes with its report, and variants of it.
    r = subprocess.run([js, "simulate", os.path.join(w, "cubes.toml"), "--out", os.path.join(w, "crun"), "--quiet"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit("campaign: fixture run of two_cubes failed: " + r.stderr)
    # A screw phantom's labels (joint-scene's bones), coarse.
    r = subprocess.run([js, "phantom-joint", "--kind", "barrel", "--inclination-deg", "40", "--deviation-deg", "10",
                        "--voxel-mm", "1.0", "--out", os.path.join(w, "pj")], capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit("campaign: fixture phantom-joint failed: " + r.stderr)
    os.symlink("loop", os.path.join(w, "loop"))
    os.symlink("nowhere/at/all", os.path.join(w, "dangling"))
    write("a_file", "not a folder\n")
    # Workflow manifests (checked up front by tools/workflow/scripts/manifest.py).
    header = "subject,fixed,moving,side,fixed_kinematics,moving_kinematics,scene\n"
    for name, rows in (("m_dot", ".,,,right,,,cubes.toml\n"), ("m_dotdot", "..,,,right,,,cubes.toml\n"),
                       ("m_missing", "a,missing.stl,cube.stl,right,,,\n"), ("m_dup", "a,,,right,,,cubes.toml\na,,,left,,,cubes.toml\n"),
                       ("m_side", "a,,,up,,,cubes.toml\n"), ("m_good", "a,,,right,,,cubes.toml\n"),
                       ("m_kin", "a,,,right,fixed.csv,,cubes.toml\n"), ("m_label", "a,ph.nii.gz:x,ph.nii.gz:3,right,,,\n")):
        write(name + ".csv", header + rows)
    write("m_cols.csv", "subject,side,colour\na,right,red\n")
    # Two box bones for joint-scene: a calcaneus 30 x 12 x 10 mm, a talus above and anterior of it.
    write("calc.stl", box_stl((0, 30), (0, 12), (0, 10)))
    write("talus.stl", box_stl((12, 28), (1, 11), (10.5, 18)))


def box_stl(xs, ys, zs):
    """A closed box as ASCII STL (12 triangles)."""
    v = [(x, y, z) for x in xs for y in ys for z in zs]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    out = "solid box\n"
    for a, b, c, d in quads:
        for t in ((a, b, c), (a, c, d)):
            out += " facet normal 0 0 0\n  outer loop\n" + "".join("   vertex %g %g %g\n" % v[i] for i in t)
            out += "  endloop\n endfacet\n"
    return out + "endsolid box\n"


# ---------------------------------------------------------------------------------------------------
# The studio's socket-level cases.

class Studio:
    def __init__(self, js, w, port=0):
        self.port = port or free_port()
        self.proc = subprocess.Popen([js, "studio", os.path.join(w, "ph.nii.gz"), "--port", str(self.port), "--out",
                                      os.path.join(w, "studio_%d.seg.nrrd" % self.port), "--force"],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.time() + 30
        while time.time() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError("studio exited early: " + self.proc.stderr.read())
            try:
                socket.create_connection(("127.0.0.1", self.port), timeout=0.5).close()
                return
            except OSError:
                time.sleep(0.1)
        raise RuntimeError("studio did not start")

    def request(self, method, path, body=None, headers=None, timeout=10):
        c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=timeout)
        h = {"Host": "127.0.0.1:%d" % self.port}
        h.update(headers or {})
        c.request(method, path, body=body, headers=h)
        r = c.getresponse()
        data = r.read()
        c.close()
        return r.status, data

    def stop(self):
        self.proc.terminate()
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def studio_second_bind(js, w):
    first = Studio(js, w)
    try:
        r = subprocess.run([js, "studio", os.path.join(w, "ph.nii.gz"), "--port", str(first.port), "--out",
                            os.path.join(w, "second.seg.nrrd"), "--force"], capture_output=True, text=True, timeout=30)
        if r.returncode != 1 or "in use" not in r.stderr:
            return "exit", "second studio: exit %d, stderr %r" % (r.returncode, r.stderr.strip())
        return "pass", ""
    except subprocess.TimeoutExpired:
        return "hang", "the second studio bound the same port and served"
    finally:
        first.stop()


def studio_half_open(js, w):
    s = Studio(js, w)
    socks = []
    try:
        for _ in range(12):
            k = socket.create_connection(("127.0.0.1", s.port))
            k.sendall(b"GET /api/info HTTP/1.1\r\nHost: 127.0.0.1:%d\r\n" % s.port)  # never finished
            socks.append(k)
        t0 = time.time()
        status, _ = s.request("GET", "/api/info", timeout=20)
        dt = time.time() - t0
        if status != 200:
            return "exit", "status %d" % status
        if dt > 4:
            return "hang", "a request behind 12 half-open connections took %.1f s" % dt
        return "pass", "%.2f s" % dt
    finally:
        for k in socks:
            k.close()
        s.stop()


def studio_parallel_slices(js, w):
    s = Studio(js, w)
    results = []

    def one(i):
        try:
            status, data = s.request("GET", "/api/slice?plane=axial&index=%d&width=2048" % (i % 40), timeout=60)
            results.append(status == 200 and data[:4] == b"\x89PNG")
        except Exception:  # noqa: BLE001 - a timeout is a failed request
            results.append(False)

    try:
        threads = [threading.Thread(target=one, args=(i,)) for i in range(40)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        bad = results.count(False)
        return ("pass", "") if bad == 0 else ("hang", "%d of 40 slice requests failed or timed out" % bad)
    finally:
        s.stop()


def studio_foreign_origin(js, w):
    s = Studio(js, w)
    try:
        status, data = s.request("POST", "/api/undo", body="{}", headers={"Origin": "http://evil.example",
                                                                          "Content-Type": "application/json"})
        text = data.decode(errors="replace")
        if status != 403 or "http://evil.example" not in text or "Origin" not in text:
            return "message", "status %d, body %s" % (status, text)
        return "pass", ""
    finally:
        s.stop()


PY_CASES = {f.__name__: f for f in (studio_second_bind, studio_half_open, studio_parallel_slices,
                                    studio_foreign_origin)}


# ---------------------------------------------------------------------------------------------------

def temporaries(w):
    found = []
    for root, dirs, files in os.walk(w):
        for n in files + dirs:
            if ".tmp-" in n:
                found.append(os.path.relpath(os.path.join(root, n), w))
    return found


def run_case(case, js, w, scenes):
    if case["command"].startswith("py:"):
        try:
            return PY_CASES[case["command"][3:]](js, w)
        except Exception as e:  # noqa: BLE001
            return "crash", "check raised: %r" % e
    command = case["command"]
    src = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    for key, value in (("js", js), ("w", w), ("scenes", scenes), ("src", src)):
        command = command.replace("{" + key + "}", value)
    try:
        r = subprocess.run(["bash", "-c", command], capture_output=True, text=True, timeout=TIMEOUT_S, cwd=w)
    except subprocess.TimeoutExpired:
        return "hang", "no exit within %d s" % TIMEOUT_S
    out = (r.stderr or "") + (r.stdout or "")
    if r.returncode < 0 or r.returncode >= 128 or "internal error" in out or "terminate called" in out:
        return "crash", "exit %d: %s" % (r.returncode, out.strip()[-300:])
    if r.returncode != case["code"]:
        return "exit", "exit %d, expected %d: %s" % (r.returncode, case["code"], out.strip()[-300:])
    if case["fragment"] and case["fragment"] not in out:
        return "message", "missing %r in: %s" % (case["fragment"], out.strip()[-300:])
    if case["code"] == 1 and len(r.stderr.strip().splitlines()) != 1:
        return "message", "stderr is not one line: %r" % r.stderr
    left = [a for a in case["absent"] if os.path.lexists(os.path.join(w, a))]
    left += temporaries(w)
    if left:
        return "partial", "left behind: " + ", ".join(left)
    return "pass", ""


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("exe")
    ap.add_argument("scenes")
    ap.add_argument("--keep", help="work in this folder and keep it")
    ap.add_argument("--only", help="comma-separated categories")
    ap.add_argument("--list", action="store_true", help="list the cases and exit")
    args = ap.parse_args()
    cases = parse_cases()
    if args.list:
        for c in cases:
            print("%-13s %s" % (c["category"], c["name"]))
        return 0
    if args.only:
        keep = set(args.only.split(","))
        cases = [c for c in cases if c["category"] in keep or c["category"] == "default-path"]
    js = os.path.abspath(args.exe)
    w = os.path.abspath(args.keep) if args.keep else tempfile.mkdtemp(prefix="jointsynth_hostile_")
    if args.keep:
        shutil.rmtree(w, ignore_errors=True)
        os.makedirs(w)
    make_fixtures(js, w, os.path.abspath(args.scenes))
    table = collections.OrderedDict()
    verdicts = ["pass", "crash", "hang", "exit", "message", "partial"]
    failed = 0
    for c in cases:
        t0 = time.time()
        verdict, detail = run_case(c, js, w, os.path.abspath(args.scenes))
        table.setdefault(c["category"], collections.Counter())[verdict] += 1
        failed += verdict != "pass"
        print("%-7s %-13s %-48s %5.1fs %s" % (verdict.upper(), c["category"], c["name"], time.time() - t0,
                                             detail if verdict != "pass" else ""), flush=True)
    print()
    print("| category | " + " | ".join(verdicts) + " |")
    print("|---|" + "---|" * len(verdicts))
    total = collections.Counter()
    for cat, counts in table.items():
        total.update(counts)
        print("| %s | " % cat + " | ".join(str(counts[v]) for v in verdicts) + " |")
    print("| **all** | " + " | ".join(str(total[v]) for v in verdicts) + " |")
    print("\nhostile campaign: %d cases, %d passed, %d failed" % (len(cases), total["pass"], failed))
    if not args.keep:
        shutil.rmtree(w, ignore_errors=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
