# SPDX-License-Identifier: GPL-3.0-or-later
"""Pure helpers (NumPy only, no bpy) that plain pytest tests on their own."""
