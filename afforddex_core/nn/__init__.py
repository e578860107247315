"""Network building blocks in plain PyTorch: PointNet++, Perceiver IO, flow matching, embeddings."""
