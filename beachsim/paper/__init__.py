"""The paper's experiments: experiment scenes run, the beach model's sigma-limit experiment."""
