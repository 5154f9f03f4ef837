# Defaults of the cohort workflow; override with --configfile or --config key=value.
manifest: manifest.csv        # relative to the working directory (snakemake --directory)
jointsynth: jointsynth        # the jointsynth binary: on PATH, or an absolute path
data: ""                      # if set: JOINTSYNTH_DATA for ${JOINTSYNTH_DATA} in the manifest and scenes
threads: 2                    # per simulate/rom/invivo job (Slurm: --cpus-per-task)
rom_grid: ["yaw=-10:10:1", "roll=-5:5:1"]
rom_threshold: 0.5            # the ROM region: feasible nodes with f >= this fraction of the best f
rom_boundary_vtp: false       # true: also the boundary .vtp series (compressed: ~0.85 MB per boundary node + 0.94 MB once on Norm_01)
