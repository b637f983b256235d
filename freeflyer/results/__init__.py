"""The results dataset: per-run Parquet records written atomically and read back."""
