"""`vkhatch view`: an interactive viewer in the browser (docs/viewer.md).

state.py: what a page asks for and the scene-file table it becomes; session.py: one page's
renderer in its own worker thread; server.py: the aiohttp server; static/: the page.
"""
