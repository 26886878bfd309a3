"""A user's agent in a process of its own: sealed in namespaces (seal.py), spoken to in bounded JSON frames (wire.py),
run by a worker that imports the agent's class (worker.py) and driven from our side (process.py)."""
