"""Sub-commands of `irltp`: one module each, exposing `register(subparsers)`.

Each module keeps its top-level imports light and imports heavy code inside its handler, so that
`irltp --help` stays fast. A handler returns an exit status (0 on success).
"""
