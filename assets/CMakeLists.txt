# Built-in assets are generated at build time by code in this folder
# (assets/generator); nothing generated is committed.
