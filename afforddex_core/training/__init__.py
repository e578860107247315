"""Training of AFM and GFM: data, checkpoints, the loop (single process or DistributedDataParallel)."""
