import os
import sys

# The private, signed model cache of the session is set up by tests/conftest.py
# (a fixture of the same name here would replace it, and entries would be signed
# with the user's own key).
sys.path.insert(0, os.path.dirname(__file__))
