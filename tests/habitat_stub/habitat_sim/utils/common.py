"""habitat_sim.utils.common: quaternions from [x, y, z, w] coefficients (numpy-quaternion in the real library)."""


class Quaternion:
    def __init__(self, w, x, y, z):
        self.w, self.x, self.y, self.z = float(w), float(x), float(y), float(z)

    def __repr__(self): return f"quaternion({self.w}, {self.x}, {self.y}, {self.z})"


def quat_from_coeffs(coeffs):
    x, y, z, w = (float(c) for c in coeffs)
    return Quaternion(w, x, y, z)
