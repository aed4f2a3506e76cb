"""Numba kernels, arrays in and arrays out (no PyVista, no files).

One module per step of the method: :mod:`.light_space` (§3.1),
:mod:`.light_buffer` (§3.2), :mod:`.occlusion` (neighbourhood and walk,
§4.1), :mod:`.project` (projection from the point, Figs. 4–6),
:mod:`.scan_convert` (bit rows), :mod:`.reference` (brute-force oracle),
:mod:`.bits` (popcount, masks), :mod:`.luxels` (the light as arrays).

Every kernel is ``@njit(cache=True, nogil=True)``: it releases the GIL, so
a computation on a worker thread (the desktop GUI's) leaves the UI thread
free to repaint and to take a Cancel.  (The ``parallel=True`` kernels let
go of it in their parallel regions anyway — measured; ``nogil`` matters
for the serial ones: light-buffer build, depth-buffer binning.)
"""
