# Tiny demo config: 3 chunks -> 3 SLURM jobs of rule area_map_chunk.
area_map:
  n_cells: 30
  chunk_size: 10
