"""Publish a generated dataset as users load datasets: Parquet, a Hugging Face dataset card, Croissant.

Needs the `export` extra (pip install 'langbench-rearrangement[export]'): pyarrow, mlcroissant, datasets, huggingface_hub.
"""
