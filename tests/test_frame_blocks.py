"""A run file's frames are written in blocks (runfile.HELD_FRAMES): every frame reaches the
file, in order and unchanged, whether the block is full, a checkpoint closes the file part-way
(suspend) or the run ends with a block half full."""
import h5py
import numpy as np

from granucol.core.simulation import Energies, State
from granucol.io import runfile
from granucol.io.runfile import RunWriter

ROLES = runfile.DEFAULT_ROLES


def _frames(writer, state, first, count):
    """Append frames first .. first + count - 1, each with positions and energies of its own."""
    for k in range(first, first + count):
        state.step, state.time = 10 * k, 0.5 * k
        state.pos[:, 0] = k + np.arange(state.n)
        state.omega[:] = -k
        writer.append_frame(state, Energies(potential=float(k), kinetic=2.0 * k, rotational=0.0,
                                            elastic=1.0, dissipated={r: 3.0 * k for r in ROLES}))


def test_frames_reach_the_file_in_blocks_at_a_suspend_and_at_the_end(tmp_path):
    n = 7
    state = State.at_rest(np.zeros((n, 2)), np.full(n, 0.5))
    state.losses = {r: np.zeros(n) for r in ROLES}
    writer = RunWriter(tmp_path / "run.h5", "collapse", "", {}, state)
    hold = runfile.HELD_FRAMES
    _frames(writer, state, 0, hold - 1)
    assert writer.n_frames == hold - 1 and writer._frames == 0   # held, not written yet
    _frames(writer, state, hold - 1, 1)
    assert writer._frames == hold and writer.n_frames == hold     # a full block goes out
    _frames(writer, state, hold, 3)
    writer.suspend()   # a checkpoint's copy: every frame so far is in the file
    with h5py.File(writer.tmp, "r") as f:
        assert f["particles/all/position/step"].shape == (hold + 3,)
    writer.resume()
    _frames(writer, state, hold + 3, 5)
    total = hold + 8
    writer.finish(state, {})
    with h5py.File(tmp_path / "run.h5", "r") as f:
        k = np.arange(total)
        pos = f["particles/all/position"]
        assert np.array_equal(pos["step"][()], 10 * k) and np.array_equal(pos["time"][()], 0.5 * k)
        assert np.array_equal(pos["value"][:, :, 0], k[:, None] + np.arange(n)[None, :])
        assert np.array_equal(f["particles/all/angular_velocity/value"][()], -k[:, None] * np.ones(n))
        assert np.array_equal(f["observables/kinetic_energy/value"][()], 2.0 * k)
        assert np.array_equal(f["observables/potential_energy/step"][()], 10 * k)
        assert np.array_equal(f["observables/dissipated_friction/value"][()], 3.0 * k)
