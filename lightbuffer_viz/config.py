"""Tunables of lightbuffer_viz, in one place (each with its reason).

Every tolerance here is *relative*: it is multiplied by a length of the scene
(its bounding diagonal, a depth, a light extent) before use, so a scene scaled
by 1e-6 or 1e6 behaves the same.
"""

#: Relative slack added to every conservative bound of the light buffer
#: (window padding, neighbourhood half-widths, per-region depth limits,
#: plane-side culling).  Bounds only decide *which* triangles are examined;
#: being generous by 1e-9 costs nothing measurable and keeps rounding (~1e-16)
#: from ever dropping a triangle that occludes a luxel.
BOUND_SLACK = 1e-9

#: Occluder parts closer than ``NEAR_PLANE * d_p`` to the receiver's depth
#: plane (in depth) are clipped away before the perspective divide.  The
#: part removed lies within ~NEAR_PLANE * (d_p + light extent) of the
#: receiver itself, so only segments that start on (or within that distance
#: of) a triangle are affected; the tests count those as ties.
NEAR_PLANE = 1e-10

#: A projected polygon whose area is below this fraction of the light's
#: bounding rectangle is a triangle seen edge-on from the receiver; it covers
#: no luxel except by a tie, and is skipped.
MIN_PROJECTED_AREA = 1e-14

#: Triangles whose area is below (this * scene diagonal)^2 are degenerate and
#: never enter a light buffer (the reference ignores them too: det == 0).
DEGENERATE_AREA = 1e-15

#: Relative distance (times the scene diagonal) under which a segment from a
#: point to a luxel counts as passing "through" a triangle edge or starting
#: on a triangle: the documented tie band in which the light buffer and the
#: reference may legitimately disagree.
TIE_TOLERANCE = 1e-9

#: A light with no mesh reaching more than this fraction of that mesh's own
#: diagonal in front of its plane faces away from the scene and is refused.
MIN_CASTER_DEPTH = 1e-9

#: Default receiver offset along the surface normal, as a fraction of the
#: receiving mesh's own bounding diagonal (fields, renders and the GUI shade
#: points slightly above surfaces so a surface does not shadow itself by
#: rounding; relative to the mesh, not the scene, so a far object added to
#: the scene changes nothing: scene.scene.receiver_offset).
RECEIVER_OFFSET = 1e-4

#: Default number of lb-regions per side of a light buffer.
DEFAULT_LB_RESOLUTION = 64
MAX_LB_RESOLUTION = 256

#: Largest luxel grid per side: one luxel row is one uint64.
MAX_LUXELS = 64

#: Points per run of ShadowSetup.occlusion / .visible: each run's bit rows and counters (8 x (gy + 6)
#: bytes per point) are the whole workspace, so memory is input + output + about 0.5 GB at most.
STREAM_POINTS = 1 << 20

#: Points per chunk handed to a kernel by the orchestration (progress bars
#: advance per chunk; each chunk is independent work).
POINT_CHUNK = 16384

#: Largest chunk of points a Dask task gets (``lbviz bench distributed``'s model: at about 3.5 ms of
#: scheduler cost per task and 400,000 points/s per worker, a task of 16,384 points spends about 8 % of
#: its time on the scheduler, one of 65,536 about 2 %); the cluster path uses chunks between POINT_CHUNK
#: and this, at least CLUSTER_TASKS_PER_WORKER per worker while the points allow (cluster.cluster_chunk).
CLUSTER_CHUNK = 65536
CLUSTER_TASKS_PER_WORKER = 4

#: Seconds a Dask scheduler (``--scheduler ADDRESS``) has to answer before the run is refused: long enough for a
#: scheduler across a network, short enough that a wrong address is said at once.
SCHEDULER_TIMEOUT_S = 10

#: Most worker processes ``--scheduler local:N`` starts on one machine.
MAX_LOCAL_WORKERS = 256

#: Default near distance of the eye depth buffer, as a fraction of the eye's
#: distance to the camera's look-at point: only hits farther than this along
#: the view axis count.  Small enough never to cut visible geometry,
#: large enough (vs. ~1e-16 rounding) that geometry passing through the eye
#: is clipped cleanly.
EYE_NEAR = 1e-9

#: A camera's ``up`` must make a sine of more than this with its view direction
#: (``|view x up| > CAMERA_UP_SINE |view| |up|``; :class:`~lightbuffer_viz.scene.Camera`).  The
#: image's right axis is ``normalize(view x up)``: as ``up`` nears the view direction that cross
#: product shrinks toward rounding (~1e-16 relative) and its direction, so the image's roll, would
#: be decided by the last bits; 1e-9 is far above that and far below any tilt meant (6e-8 degrees).
CAMERA_UP_SINE = 1e-9

#: Largest camera image side, in pixels (a typo should not ask for gigapixels).
MAX_IMAGE_SIDE = 8192

#: Relative slack of a disk light's "cell centre inside the circle" test
#: (``x^2 + y^2 <= r^2 (1 + DISK_EDGE_SLACK)``; ``AreaLight.disk``): a centre that rounding of its
#: coordinates (~1e-16 relative) alone would put outside the circle stays inside.  A guard: on the
#: disk's G x G grid the centres' squared distances are ``r^2 (a^2 + b^2) / G^2`` with integers a, b
#: of the parity opposite to G's, so ``a^2 + b^2`` is never G^2 and every centre lies at least
#: ``r^2 / G^2`` (>= 2.4e-4 r^2 for G <= MAX_LUXELS) from the circle: no mask depends on it today
#: (checked for every G from 1 to 64), and it is far too small to admit a centre that is outside.
DISK_EDGE_SLACK = 1e-12

#: Pixels per side of the screen tiles the depth buffer bins triangles into
#: (speed only: a tile's list only decides which triangles are ray-tested).
DEPTH_TILE = 16

#: The supported range of lengths (scene units): every coordinate within +-MAX_COORDINATE and every
#: nonzero size (a light's extent, a scene's diagonal) at least MIN_LENGTH.  Measured: the sphere scene
#: scaled by 1e-60 .. 1e100 gives occlusion identical to the unscaled scene, 1e-100 and 1e150 do not
#: (products of three or four coordinates underflow or overflow); the range leaves a margin.
MAX_COORDINATE = 1e50
MIN_LENGTH = 1e-50

# ---------------------------------------------------------------- refined fields (docs/design.md §13)
#: Uniform subdivision a refined field starts from: edges of at most this fraction of the meshes'
#: bounding diagonal (shadow features smaller than it between two vertices can be missed).
FIELD_START_EDGE = 1 / 100

#: Edge of the uniform field (``lbviz field --uniform``, ``refine=False`` with the CLI's default).
FIELD_UNIFORM_EDGE = 1 / 300

#: Largest occlusion difference refinement leaves along an edge longer than the minimum edge.
FIELD_TOLERANCE = 0.1

#: The typical occluder-to-receiver distance the default minimum edge assumes, as a fraction of the
#: meshes' diagonal: a light's typical penumbra is its angular size times this distance.
PENUMBRA_GAP = 1 / 20

#: Edges across a typical penumbra at the default minimum edge.
EDGES_PER_PENUMBRA = 8

# ----------------------------------------------------------------------------------------- sun studies
#: luxels per side of the sun's disk in a sun study (lbviz sun --luxels): 15 x 15 cells, 177 inside the
#: disk; the penumbra is resolved in steps of 1/15 of the disk's 0.53 degrees
SUN_LUXELS = 15
#: steps of a sun study per band of work (one Dask task; the local run sums the same bands in the same order,
#: so both give the same numbers bit for bit)
SUN_BAND_STEPS = 24
#: the linear limb-darkening coefficient u of I(mu) / I(1) = 1 - u (1 - mu) (lbviz sun --limb-darkening):
#: 0.6, the grey-atmosphere Eddington approximation I(mu) / I(1) = (2 + 3 mu) / 5 (Mihalas, Stellar
#: Atmospheres, 2nd ed. 1978, §3-3), close to the Sun's measured broadband darkening in the visible
SUN_LIMB_DARKENING_U = 0.6
#: the Sun's nominal radius (IAU 2015 Resolution B3) and the astronomical unit (IAU 2012 Resolution B2), km:
#: the disk's angular diameter at each step is 2 asin(R_sun / distance), 0.524..0.542 degrees over a year
SOLAR_RADIUS_KM = 695_700.0
ASTRONOMICAL_UNIT_KM = 149_597_870.7
#: a sun study's receivers are subdivided uniformly to this share of the meshes' diagonal unless --max-edge says
#: otherwise (coarser than a field's 1/300: a year at hourly steps is some 4,400 suns)
SUN_UNIFORM_EDGE = 1 / 100
#: the most steps one sun study may have: a year every minute (525,600) is allowed; a mistyped step
#: ("1ms") is refused in one message before any work rather than taking hours
SUN_MAX_STEPS = 1_000_000
