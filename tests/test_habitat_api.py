"""The habitat-sim API shape, checked against habitat-sim v0.2.4's source without the simulator.

tests/habitat_stub/api_v0_2_4.json records, from habitat-sim's source at tag v0.2.4 (its commit is in the file), every
API that `route2step.world.habitat.HabitatEnv` and the test stand-in (tests/habitat_stub/habitat_sim) use: parameter
names, order, kinds and defaults, return and field types, and the file:line each was read from. Comparing HabitatEnv
with EmbeddedEnv through the stand-in tests only the adapter, since the stand-in is built from EmbeddedEnv and navgrid;
what can be checked against the real library without running it is checked here:

(a) the stand-in's signatures are exactly the recorded ones (a narrower stand-in would reject calls the real library
    takes; a broader one, e.g. a default the real library lacks, would hide an adapter call the real library rejects),
    and its objects carry the recorded field defaults;
(b) the adapter uses only recorded APIs: statically (the adapter's source, resolved through the recorded types) and
    while it runs a short episode through a recording proxy, where every call must also bind to the recorded v0.2.4
    signature and every field it writes must hold a value of the recorded type;
(c) what the stand-in returns to the adapter has the recorded types (observation dicts of RGBA uint8 frames plus a bool
    `collided`, float32 3-vectors, a bool from find_path with float geodesic_distance and float32 points, ...).
"""
import ast
import builtins
import inspect
import json
import math
import numbers
import sys
import types
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parent.parent
STUB = REPO / 'tests' / 'habitat_stub'
ADAPTER = REPO / 'route2step' / 'world' / 'habitat.py'
API = json.loads((STUB / 'api_v0_2_4.json').read_text())
APIS = API['apis']
# classes from outside habitat-sim: where the stand-in has its own
EXTERNAL = {'quaternion.quaternion': 'habitat_sim.utils.common.Quaternion'}
USED = ('adapter', 'stand-in')
FACTORY = object()          # marks an attrs factory default in a signature built from the JSON


def used(e, who=USED): return bool(set(e['used_by']) & set(who))


def _drop_habitat_modules():
    for m in [m for m in sys.modules if m == 'habitat_sim' or m.startswith('habitat_sim.')]: del sys.modules[m]


@pytest.fixture(scope='module')
def hs():
    _drop_habitat_modules()
    sys.path.insert(0, str(STUB))
    try:
        import habitat_sim
        assert habitat_sim.STAND_IN, "expected the test stand-in, found another habitat_sim"
        yield habitat_sim
    finally:
        sys.path.remove(str(STUB))
        _drop_habitat_modules()


def resolve(hs, key):
    "The stand-in's object at a JSON key (habitat_sim.X.Y...), or AttributeError."
    key = EXTERNAL.get(key, key)
    assert key.split('.')[0] == 'habitat_sim', key
    obj = hs
    for part in key.split('.')[1:]: obj = getattr(obj, part)
    return obj


def owner(key): return key.rsplit('.', 1)[0]


def real_signature(e) -> inspect.Signature:
    params = []
    for p in e['signature']:
        d = p['default'] if 'default' in p else FACTORY if 'default_factory' in p else inspect.Parameter.empty
        params.append(inspect.Parameter(p['name'], getattr(inspect.Parameter, p['kind']), default=d))
    return inspect.Signature(params)


def stand_in_signature(hs, key, e) -> inspect.Signature:
    obj = resolve(hs, key)
    if e['kind'] == 'method':
        sig = inspect.signature(obj)                   # a function on the class: drop self
        return sig.replace(parameters=list(sig.parameters.values())[1:])
    return inspect.signature(obj)


def rows(sig: inspect.Signature, factories=()):
    out = []
    for p in sig.parameters.values():
        if p.default is inspect.Parameter.empty: d = 'required'
        elif p.default is FACTORY or p.name in factories: d = 'factory default'
        else: d = ('default', p.default)
        out.append((p.name, p.kind.name, d))
    return out


# ---------------------------------------------------------------------------------------------------------------
# (a) the stand-in's signatures and defaults are v0.2.4's

CALLABLES = sorted(k for k, e in APIS.items() if e['kind'] in ('class', 'method', 'function') and 'signature' in e and used(e))


def test_the_record_names_its_source():
    assert API['tag'] == 'v0.2.4' and len(API['commit']) == 40
    for k, e in APIS.items():
        f, line = e['source'].rsplit(':', 1)
        assert (f.startswith('src_python/habitat_sim/') or f.startswith('src/esp/')) and int(line) > 0, k
        assert set(e['used_by']) <= {'adapter', 'stand-in', 'reference'} and e['used_by'], k


@pytest.mark.parametrize('key', CALLABLES)
def test_stand_in_signature_is_v0_2_4s(hs, key):
    e = APIS[key]
    real = real_signature(e)
    factories = {p['name'] for p in e['signature'] if 'default_factory' in p}
    stand = stand_in_signature(hs, key, e)
    # an attrs factory default (a fresh list, array or quaternion) is a None default in the stand-in; its value is checked below
    stand_rows = [(n, k, 'factory default' if n in factories and d != 'required' else d) for n, k, d in rows(stand)]
    assert stand_rows == rows(real, factories), f"{key}: the stand-in's {stand} is not v0.2.4's {real} ({e['source']})"


NAMED = sorted(k for k, e in APIS.items() if e['kind'] in ('module', 'class', 'function', 'enum', 'enum_value', 'exception', 'alias')
               and (used(e) or e['kind'] == 'alias') and not k.startswith('quaternion.'))


@pytest.mark.parametrize('key', NAMED)
def test_stand_in_has_it_where_habitat_sim_has_it(hs, key):
    e, obj = APIS[key], resolve(hs, key)
    if e['kind'] == 'module': assert isinstance(obj, types.ModuleType)
    elif e['kind'] == 'exception': assert issubclass(obj, tuple(getattr(builtins, b) for b in e['bases']))
    elif e['kind'] == 'enum_value': assert obj.value == e['number']
    elif e['kind'] == 'alias': assert obj is resolve(hs, e['of'])
    else: assert callable(obj)


SAMPLE_ARGS = {'habitat_sim.agent.ActionSpec': ('move_forward',), 'habitat_sim.agent.ActuationSpec': (0.25,), 'habitat_sim.Configuration': (None, [])}
FIELDS = sorted(k for k, e in APIS.items() if e['kind'] == 'field' and 'default' in e)


def same_value(hs, actual, expected) -> bool:
    if isinstance(expected, dict) and 'enum' in expected: return actual == resolve(hs, expected['enum'])
    if isinstance(expected, dict) and 'quaternion_wxyz' in expected:
        return np.allclose([actual.w, actual.x, actual.y, actual.z], expected['quaternion_wxyz'])
    if isinstance(expected, dict) and expected and all(isinstance(v, dict) and set(v) == {'name', 'amount'} for v in expected.values()):
        return (isinstance(actual, dict) and set(actual) == set(expected)                     # an action space
                and all(actual[k].name == v['name'] and actual[k].actuation.amount == v['amount'] for k, v in expected.items()))
    if isinstance(expected, bool): return actual is expected
    if isinstance(expected, list):
        return len(actual) == len(expected) and (not expected or np.allclose(np.asarray(actual, float), expected))
    if isinstance(expected, float): return float(actual) == expected
    return type(actual) is type(expected) and actual == expected


@pytest.mark.parametrize('key', FIELDS)
def test_stand_in_field_defaults_are_v0_2_4s(hs, key):
    "Each recorded field default, on a freshly made stand-in object; fields only for reference are checked where the stand-in has them."
    e, cls_key = APIS[key], owner(key)
    obj = resolve(hs, cls_key)(*SAMPLE_ARGS.get(cls_key, ()))
    name = key.rsplit('.', 1)[1]
    if not hasattr(obj, name):
        assert not used(e), f"the stand-in's {cls_key} lacks {name}, which the adapter or the stand-in uses"
        pytest.skip(f"{key}: reference only, not in the stand-in")
    assert same_value(hs, getattr(obj, name), e['default']), f"{key}: {getattr(obj, name)!r} != v0.2.4's {e['default']!r} ({e.get('default_source', e['source'])})"


# ---------------------------------------------------------------------------------------------------------------
# (b) the adapter uses only recorded APIs: statically ...

def _kind(key): return APIS.get(key, {}).get('kind')


def _instance_of(spec):
    return f"inst:{spec['class']}" if isinstance(spec, dict) and spec.get('type') == 'instance' else None


def static_uses(source: str) -> set:
    """Every habitat-sim name the adapter's source reaches: its `from habitat_sim... import`s and the attribute chains on
    `self.hs` (the module), resolved through the types the JSON records (a class called gives its instance, a method its
    return type, a field its value type), across simple assignments (`pf = self.sim.pathfinder`, `self.sim = hs.Simulator(cfg)`)."""
    tree = ast.parse(source)
    uses, glob = set(), {'self.hs': 'ref:habitat_sim'}
    funcs = [n for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))]
    local = {f: {} for f in funcs}
    for n in ast.walk(tree):
        if isinstance(n, ast.ImportFrom) and n.module and n.module.split('.')[0] == 'habitat_sim':
            parts = n.module.split('.')
            uses.update('.'.join(parts[:i]) for i in range(2, len(parts) + 1))
            for a in n.names:
                uses.add(f"{n.module}.{a.name}")
                for f in funcs:
                    if any(x is n for x in ast.walk(f)): local[f][a.asname or a.name] = f"ref:{n.module}.{a.name}"
        elif isinstance(n, ast.Import):
            assert not any(a.name.startswith('habitat_sim.') for a in n.names), "resolve `import habitat_sim.x` here too"

    def typ(node, env, record=True):
        if isinstance(node, ast.Name): return env.get(node.id)
        if isinstance(node, ast.Attribute):
            s = ast.unparse(node)
            if s in glob: return glob[s]
            base = typ(node.value, env, record)
            if base is None: return None
            key = f"{base.split(':', 1)[1]}.{node.attr}"
            if record: uses.add(key)
            e = APIS.get(key, {})
            if base.startswith('ref:') and _kind(base[4:]) == 'enum': return f"inst:{base[4:]}"
            if e.get('kind') in ('module', 'class', 'function', 'enum', 'exception', 'alias'): return f"ref:{key}"
            if e.get('kind') == 'method': return f"meth:{key}"
            return _instance_of(e.get('value'))
        if isinstance(node, ast.Call):
            f = typ(node.func, env, record)
            if f is None: return None
            k = f.split(':', 1)[1]
            if f.startswith('ref:') and _kind(k) == 'class': return f"inst:{k}"
            if f.startswith('ref:') and _kind(k) == 'alias': return f"inst:{APIS[k]['of']}"
            if _kind(k) in ('function', 'method'): return _instance_of(APIS[k].get('returns'))
            return None
        if isinstance(node, ast.Subscript): return glob.get(ast.unparse(node.value) + '[]')
        return None

    def assign(target, t, env):
        if t is None: return
        if isinstance(target, ast.Name): env[target.id] = t
        elif isinstance(target, ast.Attribute) and ast.unparse(target).startswith('self.'): glob[ast.unparse(target)] = t
        elif isinstance(target, ast.Subscript): glob[ast.unparse(target.value) + '[]'] = t

    for _ in range(3):                 # assignments, to a fixed point (flow-insensitive; names are per function)
        for f in funcs:
            for n in ast.walk(f):
                if isinstance(n, ast.Assign):
                    for tgt in n.targets:
                        if isinstance(tgt, ast.Tuple) and isinstance(n.value, ast.Tuple):
                            for a, b in zip(tgt.elts, n.value.elts): assign(a, typ(b, local[f], False), local[f])
                        else: assign(tgt, typ(n.value, local[f], False), local[f])
    for f in funcs:
        for n in ast.walk(f):
            if isinstance(n, ast.Attribute): typ(n, local[f])
    return uses


def test_adapter_source_uses_only_recorded_apis():
    uses = static_uses(ADAPTER.read_text())
    unknown = sorted(uses - set(APIS))
    assert not unknown, f"route2step/world/habitat.py uses habitat-sim APIs not recorded from v0.2.4: {unknown}"
    missing = sorted(k for k, e in APIS.items() if 'adapter' in e['used_by'] and k not in uses)
    assert not missing, f"the JSON says the adapter uses {missing}, but its source does not"


def test_the_static_resolver_sees_what_it_should():
    src = '\n'.join(["class E:",
                     "    def g(self): self.sim = self.hs.Simulator(0)",
                     "    def f(self):",
                     "        from habitat_sim.errors import Boom",
                     "        hs = self.hs",
                     "        pf = self.sim.pathfinder",
                     "        pf.teleport(1)",
                     "        self.sim.get_agent(0).fly()",
                     "        hs.agent.Nope()"])
    uses = static_uses(src)
    # habitat-lab's simulator wrapper has previous_step_collided; habitat-sim's Simulator does not, so it is flagged
    assert 'habitat_sim.Simulator.previous_step_collided' in static_uses(ADAPTER.read_text() + "\n    def bad(self): return self.sim.previous_step_collided\n") - set(APIS)
    assert {'habitat_sim.errors.Boom', 'habitat_sim.nav.PathFinder.teleport', 'habitat_sim.agent.Agent.fly', 'habitat_sim.agent.Nope'} <= uses


# ... and while it runs, through a recording proxy

class Rec:
    "A proxy that logs every attribute read, write and call the adapter makes on habitat-sim objects (the stand-in sees the unwrapped ones)."
    __slots__ = ('_t', '_k', '_log', '_types')

    def __init__(self, target, key, log, type_keys):
        for a, v in (('_t', target), ('_k', key), ('_log', log), ('_types', type_keys)): object.__setattr__(self, a, v)

    def _wrap(self, v, key=None):
        if isinstance(v, types.ModuleType) or (key is not None and (inspect.isclass(v) or callable(v))):
            return Rec(v, key, self._log, self._types)
        k = self._types.get(type(v))
        return Rec(v, k, self._log, self._types) if k else v

    def __getattr__(self, a):
        key, v = f"{self._k}.{a}", getattr(self._t, a)
        self._log.append(('get', key, v))
        return self._wrap(v, key)

    def __setattr__(self, a, v):
        v = unwrap(v)
        self._log.append(('set', f"{self._k}.{a}", v))
        setattr(self._t, a, v)

    def __call__(self, *args, **kwargs):
        args, kwargs = unwrap(args), unwrap(kwargs)
        try: r = self._t(*args, **kwargs)
        except Exception as ex:
            self._log.append(('call', self._k, args, kwargs, ex)); raise
        self._log.append(('call', self._k, args, kwargs, r))
        return self._wrap(r)


def unwrap(x):
    if isinstance(x, Rec): return object.__getattribute__(x, '_t')
    if isinstance(x, (list, tuple)): return type(x)(unwrap(v) for v in x)
    if isinstance(x, dict): return {unwrap(k): unwrap(v) for k, v in x.items()}
    return x


@pytest.fixture(scope='module')
def episode(hs, tmp_path_factory):
    "A short HabitatEnv run through the recording proxy, touching every path of the adapter; returns the log."
    from route2step.core import Pose, MOVE_FORWARD, TURN_LEFT, STOP
    from route2step.world.habitat import HabitatEnv
    from route2step.world.houses import generate_house, write_house
    d = tmp_path_factory.mktemp('habitat_api')
    house = generate_house(3)
    a, b = write_house(house, d / 'scenes', 'a'), write_house(house, d / 'scenes', 'b')
    mid = lambda r: [(r.rect[0] + r.rect[2]) / 2, r.floor_y, (r.rect[1] + r.rect[3]) / 2]
    start, goal = mid(house.rooms[0]), mid(house.rooms[-1])
    far = np.array(start) + [500.0, 0.0, 500.0]
    type_keys = {resolve(hs, k): k for k, e in APIS.items() if e['kind'] in ('class', 'enum')}
    log = []
    env = HabitatEnv(d / 'scenes', width=32, height=24, max_steps=30)
    env.hs = Rec(env.hs, 'habitat_sim', log, type_keys)
    env.reset(seed=3, options={'scene': a, 'start': Pose(start, 0.3), 'goal': goal})
    for _ in range(12):
        act = env.expert_action()
        env.peek(act); env.peek(MOVE_FORWARD)
        env.step(act)
        if act == STOP: break
    env.reset(options={'scene': a, 'start': Pose(start, 0.3), 'goal': goal})
    for _ in range(25):                                         # into a wall, for a collision
        if env.step(MOVE_FORWARD)[4]['collided']: break
    env.pose = Pose(start, 1.0); env.set_pose(Pose(start, 0.5)); env.step(TURN_LEFT)
    env.expert_action(Pose(start, 2.0)); env.expert_action(far); env.geodesic_distance(start, far)
    env.reset(options={'scene': b, 'start': Pose(start, 0.0)})     # another scene: reconfigure
    env.close()
    ns = HabitatEnv(d / 'scenes', width=16, height=12, allow_sliding=False)
    ns.hs = Rec(ns.hs, 'habitat_sim', log, type_keys)
    ns.reset(options={'scene': a, 'start': Pose(start, 0.0), 'goal': goal}); ns.peek(MOVE_FORWARD); ns.close()
    return log


def test_adapter_run_uses_only_recorded_apis(episode):
    seen = {ev[1] for ev in episode}
    unknown = sorted(seen - set(APIS))
    assert not unknown, f"HabitatEnv used habitat-sim APIs not recorded from v0.2.4: {unknown}"
    assert seen <= static_uses(ADAPTER.read_text()), "the static check missed what the run used"
    calls = {ev[1] for ev in episode if ev[0] == 'call'}
    assert {'habitat_sim.Simulator', 'habitat_sim.Simulator.step', 'habitat_sim.Simulator.reconfigure', 'habitat_sim.Simulator.seed',
            'habitat_sim.nav.PathFinder.try_step', 'habitat_sim.nav.PathFinder.try_step_no_sliding', 'habitat_sim.nav.PathFinder.find_path',
            'habitat_sim.nav.GreedyGeodesicFollower.next_action_along', 'habitat_sim.agent.Agent.set_state', 'habitat_sim.Simulator.close'} <= calls


def test_adapter_calls_bind_to_v0_2_4_signatures(episode, hs):
    for ev in (ev for ev in episode if ev[0] == 'call'):
        _, key, args, kwargs, _ = ev
        e = APIS[key]
        if 'signature' not in e: continue
        try: bound = real_signature(e).bind(*args, **kwargs)
        except TypeError as ex: pytest.fail(f"HabitatEnv calls {key}{tuple(args)} {kwargs}, which v0.2.4's {real_signature(e)} rejects: {ex}")
        for name, spec in e.get('accepts', {}).items():
            assert conforms(spec, bound.arguments[name], {'hs': hs}), f"{key}: {name}={bound.arguments[name]!r} is not {spec}"


def test_adapter_writes_fields_v0_2_4_accepts(episode, hs):
    writes = [ev for ev in episode if ev[0] == 'set']
    assert writes
    for _, key, v in writes:
        assert 'accepts' in APIS[key], f"{key}: written by HabitatEnv but not a recorded writable field"
        assert conforms(APIS[key]['accepts'], v, {'hs': hs}), f"HabitatEnv writes {key} = {v!r}; v0.2.4 takes {APIS[key]['accepts']}"


def conforms(spec, v, ctx) -> bool:
    "Whether value `v` has the JSON type `spec`; `ctx`: the stand-in module (hs), and the sensor uuids and action keys configured."
    t = spec['type']
    if t == 'bool': return type(v) is bool
    if t == 'float': return isinstance(v, float)
    if t == 'int': return isinstance(v, numbers.Integral) and not isinstance(v, bool)
    if t == 'number': return isinstance(v, numbers.Real) and not isinstance(v, bool)
    if t == 'str': return isinstance(v, str)
    if t == 'None': return v is None
    if t == 'list': return isinstance(v, list) and all(conforms(spec['of'], x, ctx) for x in v) if 'of' in spec else isinstance(v, list)
    if t == 'sequence':
        ok = not isinstance(v, (str, bytes)) and len(v) == spec['len']
        kind = {'int': numbers.Integral, 'number': numbers.Real}[spec['of']]
        ok = ok and all(isinstance(x, kind) and not isinstance(x, bool) for x in (v.tolist() if isinstance(v, np.ndarray) else v))
        return ok and (not spec.get('finite') or bool(np.all(np.isfinite(np.asarray(v, float)))))
    if t == 'ndarray':
        return (isinstance(v, np.ndarray) and v.dtype == np.dtype(spec['dtype']) and ('shape' not in spec or list(v.shape) == spec['shape'])
                and ('ndim' not in spec or v.ndim == spec['ndim']) and ('channels' not in spec or v.shape[-1] == spec['channels']))
    if t == 'enum': return isinstance(v, resolve(ctx['hs'], spec['enum']))
    if t == 'instance':
        if not isinstance(v, resolve(ctx['hs'], spec['class'])): return False
        if spec.get('unit') and not np.isclose(v.w ** 2 + v.x ** 2 + v.y ** 2 + v.z ** 2, 1.0, rtol=1e-4, atol=0): return False
        return all(conforms(s, getattr(v, f), ctx) for f, s in spec.get('fields', {}).items())
    if t == 'dict':
        if not isinstance(v, dict): return False
        if 'sensor_value' not in spec: return True
        extra = spec.get('extra', {})
        return (set(v) == set(ctx['sensors']) | set(extra) and all(conforms(spec['sensor_value'], v[u], ctx) for u in ctx['sensors'])
                and all(conforms(s, v[k], ctx) for k, s in extra.items()))
    if t == 'action_key': return v is None or v in ctx['actions']
    raise AssertionError(f"unknown type spec {spec}")


# ---------------------------------------------------------------------------------------------------------------
# (c) what the stand-in returns has v0.2.4's types

def _ctx(episode, hs):
    "The sensors and actions HabitatEnv configured (from its Configuration(sim_cfg, agents) call)."
    cfg = next(ev for ev in episode if ev[0] == 'call' and ev[1] == 'habitat_sim.Configuration')
    bound = real_signature(APIS['habitat_sim.Configuration']).bind(*cfg[2], **cfg[3])
    agent = bound.arguments['agents'][0]
    return {'hs': hs, 'sensors': [s.uuid for s in agent.sensor_specifications], 'actions': list(agent.action_space)}


def test_returns_to_the_adapter_have_v0_2_4_types(episode, hs):
    ctx, checked = _ctx(episode, hs), set()
    for ev in episode:
        if ev[0] == 'call' and not isinstance(ev[4], Exception) and 'returns' in APIS[ev[1]]:
            assert conforms(APIS[ev[1]]['returns'], ev[4], ctx), f"{ev[1]} returned {ev[4]!r}, not v0.2.4's {APIS[ev[1]]['returns']}"
            checked.add(ev[1])
        if ev[0] == 'get' and 'value' in APIS[ev[1]]:
            assert conforms(APIS[ev[1]]['value'], ev[2], ctx), f"{ev[1]} is {ev[2]!r}, not v0.2.4's {APIS[ev[1]]['value']}"
            checked.add(ev[1])
    assert {'habitat_sim.Simulator.step', 'habitat_sim.Simulator.get_sensor_observations', 'habitat_sim.agent.Agent.get_state',
            'habitat_sim.nav.PathFinder.find_path', 'habitat_sim.ShortestPath.geodesic_distance', 'habitat_sim.nav.PathFinder.try_step',
            'habitat_sim.nav.GreedyGeodesicFollower.next_action_along', 'habitat_sim.Simulator.pathfinder', 'quaternion.quaternion.w'} <= checked
    steps = [ev[4] for ev in episode if ev[0] == 'call' and ev[1] == 'habitat_sim.Simulator.step']
    assert any(o['collided'] for o in steps) and not all(o['collided'] for o in steps)
    finds = [ev[4] for ev in episode if ev[0] == 'call' and ev[1] == 'habitat_sim.nav.PathFinder.find_path']
    assert True in finds and False in finds
    assert any(ev[0] == 'call' and isinstance(ev[4], hs.errors.GreedyFollowerError) for ev in episode)


def test_find_path_fills_the_shortest_path_as_v0_2_4(episode, hs):
    "find_path's bool, and the ShortestPath it fills: float geodesic_distance, float32 (3,) points from start to end (none and inf without a path)."
    ctx = {'hs': hs}
    paths = [ev[2][0] for ev in episode if ev[0] == 'call' and ev[1] == 'habitat_sim.nav.PathFinder.find_path']
    found = [ev[4] for ev in episode if ev[0] == 'call' and ev[1] == 'habitat_sim.nav.PathFinder.find_path']
    pts, gd = APIS['habitat_sim.ShortestPath.points']['value'], APIS['habitat_sim.ShortestPath.geodesic_distance']['value']
    for path, ok in zip(paths, found):
        assert conforms(pts, path.points, ctx) and conforms(gd, path.geodesic_distance, ctx)
        assert conforms(APIS['habitat_sim.ShortestPath.requested_start']['value'], path.requested_start, ctx)
        if ok:
            assert len(path.points) >= 2 and math.isfinite(path.geodesic_distance)
            length = sum(np.linalg.norm(p - q) for p, q in zip(path.points[1:], path.points[:-1]))
            assert length <= path.geodesic_distance + 0.5          # a polyline along the path the distance measures
        else: assert path.points == [] and path.geodesic_distance == math.inf


def test_spl_from_the_simulators_geodesic_or_the_datasets(hs, tmp_path):
    """SPL's shortest path under a simulator: the geodesic distance the simulator's pathfinder gives at reset (as
    habitat-lab's SPL), or the dataset's `info.geodesic_distance`; the record says which was used."""
    from route2step.core import Episode, quaternion_from_heading
    from route2step.navigation.evaluate import run_episode
    from route2step.world.habitat import HabitatEnv
    from route2step.world.houses import generate_house, write_house
    house = generate_house(3)
    write_house(house, tmp_path / 'scenes', 'a')
    mid = lambda r: np.array([(r.rect[0] + r.rect[2]) / 2, r.floor_y, (r.rect[1] + r.rect[3]) / 2])
    start, goal = mid(house.rooms[0]), mid(house.rooms[-1])
    ep = Episode('1', 'a/a.glb', start, tuple(quaternion_from_heading(0.0)), goal, 'Walk.', np.array([start, goal]),
                 geodesic_distance=99.0)                          # the dataset's value, deliberately not the simulator's

    class Stop:
        decisions = []
        def reset(self, instruction): pass
        def act(self, frame): return 0
    env = HabitatEnv(tmp_path / 'scenes', width=16, height=12)
    try:
        by_sim, by_data = run_episode(env, Stop(), ep, 5, shortest_path='simulator'), run_episode(env, Stop(), ep, 5)
        sim = env.geodesic_distance(start, goal)                  # the scene is loaded now
        assert math.isfinite(sim) and sim != 99.0
    finally:
        env.close()
    assert (by_sim['shortest_path'], by_sim['shortest_path_m']) == ('simulator', pytest.approx(sim))
    assert (by_data['shortest_path'], by_data['shortest_path_m']) == ('dataset', 99.0)
    with pytest.raises(ValueError, match="shortest_path must be 'dataset' or 'simulator'"):
        run_episode(None, Stop(), ep, 5, shortest_path='geodesic')
