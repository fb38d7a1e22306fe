"""Balls as VTK legacy polydata (ParaView opens it: apply a Glyph filter, sphere, scaled by 'radius')."""
import numpy as np


def write_balls(path, positions, radii, point_data):
    """Write *positions* (n x 3) with scalar or 3-vector fields from *point_data* (name -> array).

    :param str path: file name, conventionally ``*.vtk``.
    :param radii: ball radii [m], written as the scalar field 'radius'.
    :param dict point_data: more fields, each of length n (scalars) or n x 3 (vectors).
    """
    pos = np.asarray(positions, dtype=float).reshape(-1, 3)
    n = len(pos)
    fields = dict(radius=np.asarray(radii, dtype=float))
    fields.update(point_data)
    with open(path, 'w') as f:
        f.write('# vtk DataFile Version 3.0\nmsflow balls\nASCII\nDATASET POLYDATA\n')
        f.write('POINTS %d double\n' % n)
        np.savetxt(f, pos, fmt='%.9g')
        f.write('VERTICES %d %d\n' % (n, 2 * n))
        np.savetxt(f, np.column_stack([np.ones(n, int), np.arange(n)]), fmt='%d')
        f.write('POINT_DATA %d\n' % n)
        for name, values in fields.items():
            v = np.asarray(values, dtype=float)
            if v.shape != (n,) and v.shape != (n, 3):
                raise ValueError('point_data %r: expected %d values or %d x 3, got shape %s' % (name, n, n, v.shape))
            if v.ndim == 1:
                f.write('SCALARS %s double 1\nLOOKUP_TABLE default\n' % name)
            else:
                f.write('VECTORS %s double\n' % name)
            np.savetxt(f, v.reshape(n, -1), fmt='%.9g')


def read_balls(path):
    """(positions, fields) of a file written by :func:`write_balls` (for tests and quick checks)."""
    with open(path) as f:
        lines = f.read().split('\n')
    k = next(i for i, l in enumerate(lines) if l.startswith('POINTS'))
    n = int(lines[k].split()[1])
    pos = np.loadtxt(lines[k + 1:k + 1 + n]).reshape(n, 3)
    fields, i = {}, next(i for i, l in enumerate(lines) if l.startswith('POINT_DATA')) + 1
    while i < len(lines) and lines[i]:
        head = lines[i].split()
        if head[0] == 'SCALARS':
            fields[head[1]] = np.loadtxt(lines[i + 2:i + 2 + n]).reshape(n)
            i += 2 + n
        else:
            fields[head[1]] = np.loadtxt(lines[i + 1:i + 1 + n]).reshape(n, 3)
            i += 1 + n
    return pos, fields
