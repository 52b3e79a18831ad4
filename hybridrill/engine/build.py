"""The constructors of the engine's structures (:mod:`hybridrill.engine.state`), compiled
and cached like the rest of the engine (numba's own constructors are compiled again in every
process)."""

from numba.experimental import structref

from .jit import jit
from .state import MODEL_TYPE, RUN_TYPE

__all__ = ["new_model", "new_run"]


@jit
def new_model(
    inst,
    usrc,
    udef,
    dmode,
    dedge,
    dsurf,
    lmap,
    kern,
    members,
    bounds,
    evaluator,
    p,
    u,
    y,
    xd,
    ud,
    yd,
    xdd,
    udd,
    ydd,
    raw,
    rate,
    rate2,
    size,
    cond,
    one,
    after,
):
    """A new model: the arrays of its fields, in order."""
    st = structref.new(MODEL_TYPE)
    st.inst = inst
    st.usrc = usrc
    st.udef = udef
    st.dmode = dmode
    st.dedge = dedge
    st.dsurf = dsurf
    st.lmap = lmap
    st.kern = kern
    st.members = members
    st.bounds = bounds
    st.evaluator = evaluator
    st.p = p
    st.u = u
    st.y = y
    st.xd = xd
    st.ud = ud
    st.yd = yd
    st.xdd = xdd
    st.udd = udd
    st.ydd = ydd
    st.raw = raw
    st.rate = rate
    st.rate2 = rate2
    st.size = size
    st.cond = cond
    st.one = one
    st.after = after
    return st


@jit
def new_run(
    model,
    x,
    m,
    s,
    skip,
    forced,
    sliding,
    owners,
    pending,
    F,
    I,
    wt,
    ww,
    nrate,
    entered,
    prior,
    ev,
    g0,
    g1,
    r0,
    r1,
    xp,
    xr,
    A,
    b,
    jumps,
    bad,
    tr_t,
    tr_i,
    tr_x,
    pt_t,
    pt_y,
    iv_k,
    iv_s,
    iv_y,
    iv_c,
    sg,
    K,
    f,
    f_new,
    y_new,
    work,
    coef,
    y_old,
    sf,
    si,
    tA,
    tB,
    tC,
    tE,
    tE3,
    tP,
    tAx,
    tCx,
):
    """A new run: the arrays of its fields, in order."""
    st = structref.new(RUN_TYPE)
    st.model = model
    st.x = x
    st.m = m
    st.s = s
    st.skip = skip
    st.forced = forced
    st.sliding = sliding
    st.owners = owners
    st.pending = pending
    st.F = F
    st.I = I
    st.wt = wt
    st.ww = ww
    st.nrate = nrate
    st.entered = entered
    st.prior = prior
    st.ev = ev
    st.g0 = g0
    st.g1 = g1
    st.r0 = r0
    st.r1 = r1
    st.xp = xp
    st.xr = xr
    st.A = A
    st.b = b
    st.jumps = jumps
    st.bad = bad
    st.tr_t = tr_t
    st.tr_i = tr_i
    st.tr_x = tr_x
    st.pt_t = pt_t
    st.pt_y = pt_y
    st.iv_k = iv_k
    st.iv_s = iv_s
    st.iv_y = iv_y
    st.iv_c = iv_c
    st.sg = sg
    st.K = K
    st.f = f
    st.f_new = f_new
    st.y_new = y_new
    st.work = work
    st.coef = coef
    st.y_old = y_old
    st.sf = sf
    st.si = si
    st.tA = tA
    st.tB = tB
    st.tC = tC
    st.tE = tE
    st.tE3 = tE3
    st.tP = tP
    st.tAx = tAx
    st.tCx = tCx
    return st
