"""The paper's baselines (Tables 1–2), each a `evaluate.Method` scored by the one harness."""
