"""The plain reference implementation of E-SPA's dynamic program: a straightforward pure-Python triple loop
(step k, segment end j, segment start i) that sums each candidate segment's frame costs directly. It is the oracle
the fast DP is tested against (tests/test_espa.py) and the baseline of bench/espa_dp.py; it is not used by the
package."""
import math


def reference_dp(L, lambda_dur=0.05, max_len_factor=2.0):
    """Optimal (boundaries, cost) for frame costs L (a T x n nested list or array), segments of at most
    floor(max_len_factor * T / n) frames, duration target T / n."""
    T, n = len(L), len(L[0])
    lmax = max(1, int(math.floor(max_len_factor * T / n + 1e-9)))
    target = T / n
    INF = float('inf')
    D = [[INF] * (T + 1) for _ in range(n + 1)]
    B = [[-1] * (T + 1) for _ in range(n + 1)]
    D[0][0] = 0.0
    for k in range(n):
        for j in range(k + 1, T - (n - 1 - k) + 1):
            for i in range(max(k, j - lmax), j):
                if D[k][i] == INF:
                    continue
                seg = 0.0
                for t in range(i, j):
                    seg += L[t][k]
                c = D[k][i] + seg + lambda_dur * (j - i - target) ** 2
                if c < D[k + 1][j]:
                    D[k + 1][j], B[k + 1][j] = c, i
    if D[n][T] == INF:
        raise ValueError('infeasible')
    b = [T]
    for k in range(n, 0, -1):
        b.append(B[k][b[-1]])
    return tuple(reversed(b)), D[n][T]
