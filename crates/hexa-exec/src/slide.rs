//! The sliding mode (`--on-chatter slide`, [`super::ChatterOptions::slide`]): where a run
//! switches A → B on a surface that both flows push into (Filippov's condition, the checker's
//! test: `analysis::surface::filippov`), it does not jump; it slides along the surface on the
//! convex combination α·f_A + (1 − α)·f_B of the two flows (and the same combination of the two
//! behaviours' outputs, which the plant is advanced with), α chosen so that the combination is
//! tangent to the surface.
//!
//! Each step is RK4 with α held over the step; α is then corrected (Newton's method with a
//! secant slope; the first α is the equivalent control α = σ_B / (σ_B − σ_A) at the slide's
//! start, σ_X the derivative of the surface function along f_X, then the last step's α
//! extrapolated, with its slope) until the step ends on the surface, |s| ≤ 10⁻¹⁰·(1 + the
//! comparison's operands): the state is kept on the surface through the flows, so the error
//! does not drift, and the plant (whose state the executor cannot move) goes along. The mode
//! ends, located by bisection to `event_tol` like an event, where one normal component changes
//! sign (the state leaves into the behaviour whose flow then points away from the surface:
//! into A, or B through the edge A → B) or another edge of A or B holds (it fires). Only two
//! behaviours slide: chattering among more (the intersection of surfaces) is not simulated, and
//! the detector stops the run there. A pair whose edges have resets does not slide.

use super::{Event, Executor, Halt, Observer, Plant, SlideExit, SlideInterval};
use crate::surface;
use hexa_core::interp::{self, Cmp, Hooks};
use hexa_core::interval::Tri;
use hexa_core::ir::Code;
use hexa_core::sema::model::{BehaviourId, EdgeId, Source};

/// The step ends on the surface within this, relative to `1 + ` the comparison's operands.
const ON_SURFACE: f64 = 1e-10;
/// Corrections of α per step.
const MAX_CORRECTIONS: usize = 16;
/// How far α may leave [0, 1] (rounding) and the combination still be convex.
const ALPHA_SLACK: f64 = 1e-9;

/// The run's sliding mode, while it slides.
#[derive(Debug, Clone, Copy)]
pub(super) struct Sliding {
    a: BehaviourId,
    b: BehaviourId,
    e1: EdgeId,
    e2: EdgeId,
    /// The comparison (op index) of the guard of `e1` whose surface it slides on.
    pc: usize,
    /// The sign of the surface function on A's side.
    side_a: f64,
    /// The weight of A's flow.
    pub(super) alpha: f64,
    t_start: f64,
    /// σ_A and σ_B at the last state tested (`exit_at`).
    sigma: Option<(f64, f64)>,
    /// The last step's change of α, and its secant slope of the surface function at the step's
    /// end against α, per second of step: the next step's first guess and first slope.
    dalpha: f64,
    slope_per_s: Option<f64>,
}

impl Sliding {
    pub(super) fn pair(&self) -> (BehaviourId, BehaviourId) {
        (self.a, self.b)
    }
    pub(super) fn edges(&self) -> [EdgeId; 2] {
        [self.e1, self.e2]
    }
    pub(super) fn t_start(&self) -> f64 {
        self.t_start
    }
}

/// The value of the surface function at one comparison, and its operands' magnitude.
struct SurfaceValue {
    pc: usize,
    s: Option<(f64, f64)>,
}

impl Hooks<f64> for SurfaceValue {
    fn decide(&mut self, pc: usize, cmp: Cmp, s: f64, scale: f64) -> Tri {
        if pc == self.pc {
            self.s = Some((s, scale));
        }
        Tri::from_bool(cmp.holds(s))
    }
}

/// The surface function of the comparison at `pc` of `code` on the frame (which the code's
/// temporaries are written into, as by the machine), with its operands' magnitude.
fn surface_value(code: &Code, pc: usize, frame: &mut [f64]) -> Option<(f64, f64)> {
    let mut h = SurfaceValue { pc, s: None };
    interp::run(code.ops(), frame, &mut h).ok()?;
    h.s
}

impl<P: Plant> Executor<'_, P> {
    /// Before the edge `e` fires from the current behaviour at the current instant: where
    /// Filippov's condition holds there, enters the sliding mode instead (and says so); returns
    /// whether it did.
    pub(super) fn try_slide(
        &mut self,
        e: EdgeId,
        obs: &mut impl Observer<P::State>,
    ) -> Result<bool, Halt> {
        if !self.options.chatter.slide {
            return Ok(false);
        }
        let dy = &self.dynamics;
        let model = self.model;
        let a = self.behaviour;
        let edge = &model.edges[e.index()];
        let b = edge.target;
        if b == a
            || !edge.resets.is_empty()
            || !matches!(edge.source, Source::Behaviour(_) | Source::Any)
        {
            return Ok(false);
        }
        // The test point: the state moved back onto the surface along A's flow.
        let sc = &mut self.scratch.surface;
        if dy.switch_point(a, e, &self.frame, sc).is_none() {
            return Ok(false);
        }
        let Some(w) = surface::filippov_in(dy, model, a, e, &sc.point, &mut sc.filippov) else {
            return Ok(false);
        };
        if !model.edges[w.e2.index()].resets.is_empty() {
            return Ok(false);
        }
        let denom = w.normal_b - w.normal_a;
        let alpha = if denom != 0.0 {
            w.normal_b / denom
        } else {
            0.5
        };
        self.sliding = Some(Sliding {
            a,
            b,
            e1: e,
            e2: w.e2,
            pc: w.pc,
            side_a: -w.normal_a.signum(),
            alpha,
            t_start: self.t,
            sigma: None,
            dalpha: 0.0,
            slope_per_s: None,
        });
        self.summary.events += 1;
        obs.event(&Event::SlideStart {
            t_s: self.t,
            behaviours: [a, b],
            edges: [e, w.e2],
            normal_components: [w.normal_a, w.normal_b],
        });
        self.mix_outputs()?;
        Ok(true)
    }

    /// Runs the outputs of A and B at the current frame into `scratch.out_a`/`out_b`.
    fn slide_outputs(&mut self) -> Result<(), Halt> {
        let s = self.sliding.expect("sliding");
        for (b, into_a) in [(s.a, true), (s.b, false)] {
            let cb = &self.code.behaviours[b.index()];
            cb.flows
                .run_loaded(&mut self.frame)
                .map_err(|t| self.trap(t))?;
            let out = if into_a {
                &mut self.scratch.out_a
            } else {
                &mut self.scratch.out_b
            };
            for (o, port) in cb.outputs.iter().zip(&self.out_ports) {
                let (sl, w, at) = (o.slot as usize, o.width as usize, port.slot as usize);
                out[at..at + w].copy_from_slice(&self.frame[sl..sl + w]);
            }
        }
        Ok(())
    }

    /// The outputs of A and B at the current frame, combined with the current α, into
    /// `outputs`.
    pub(super) fn mix_outputs(&mut self) -> Result<(), Halt> {
        self.slide_outputs()?;
        self.set_mixed_outputs();
        Ok(())
    }

    fn set_mixed_outputs(&mut self) {
        let alpha = self.sliding.expect("sliding").alpha;
        for ((o, a), b) in self
            .outputs
            .iter_mut()
            .zip(&self.scratch.out_a)
            .zip(&self.scratch.out_b)
        {
            *o = alpha * a + (1.0 - alpha) * b;
        }
    }

    /// The surface function at the current frame and its tolerance.
    fn surface_now(&mut self) -> Option<(f64, f64)> {
        let s = self.sliding.expect("sliding");
        let code = &self.code.edges[s.e1.index()].guard;
        surface_value(code, s.pc, &mut self.frame).map(|(v, scale)| (v, ON_SURFACE * (1.0 + scale)))
    }

    /// σ_A and σ_B at the current frame: the derivatives of the surface function along A's and
    /// B's flows (the checker's directions).
    fn normals_now(&mut self) -> Option<(f64, f64)> {
        let s = self.sliding.expect("sliding");
        let dy = &self.dynamics;
        let sc = &mut self.scratch.surface;
        let sa = dy.rate_along(s.a, s.e1, s.pc, &self.frame, sc)?;
        let sb = dy.rate_along(s.b, s.e1, s.pc, &self.frame, sc)?;
        Some((sa, sb))
    }

    /// Slides `h` from the step's start (`scratch.y0`, the plant's state, `t0`, `dwell0`; the outputs of A and
    /// B in `scratch`), correcting α until the step ends on the surface; leaves the frame at the
    /// end and returns the plant's state there, how the mode ends if it does not hold there, and
    /// the weight the last flow had.
    fn slide_over(
        &mut self,
        t0: f64,
        dwell0: f64,
        h: f64,
        (sigma_a, sigma_b): (f64, f64),
        predict: bool,
    ) -> Result<(P::State, Option<SlideExit>, f64), Halt> {
        let sl = self.sliding.expect("sliding");
        let start_alpha = sl.alpha;
        // A whole step starts from the last step's α extrapolated, and its slope.
        let mut alpha = if predict {
            start_alpha + sl.dalpha
        } else {
            start_alpha
        };
        let mut slope = match sl.slope_per_s {
            Some(k) if predict => k * h,
            _ => h * (sigma_a - sigma_b),
        };
        let mut secant = None;
        let mut last: Option<(f64, f64)> = None;
        let mut result = None;
        for _ in 0..MAX_CORRECTIONS {
            self.sliding.as_mut().expect("sliding").alpha = alpha;
            self.set_mixed_outputs();
            self.flow(t0, dwell0, h)?;
            let state = self.flowed_state;
            let Some((s, tol)) = self.surface_now() else {
                let a = self.sliding.expect("sliding").a;
                self.sliding.as_mut().expect("sliding").alpha = start_alpha;
                return Ok((state, Some(SlideExit::Into(a)), alpha));
            };
            result = Some((state, alpha, s, tol));
            if s.abs() <= tol {
                break;
            }
            if let Some((a0, s_a0)) = last {
                if alpha != a0 && s != s_a0 {
                    slope = (s - s_a0) / (alpha - a0);
                    secant = Some(slope);
                }
            }
            let next = alpha - s / slope;
            if !next.is_finite() {
                break;
            }
            last = Some((alpha, s));
            alpha = next;
        }
        // The frame is at the end of the last flow, with weight `alpha`.
        let (state, alpha, s, tol) = result.expect("one flow at least");
        let exit = self.exit_at(alpha, s.abs() <= tol, s)?;
        // The next step starts from this α; a bisection's trial leaves it as it was.
        let next = self.sliding.as_mut().expect("sliding");
        if exit.is_none() {
            next.alpha = alpha.clamp(0.0, 1.0);
            if predict {
                next.dalpha = next.alpha - start_alpha;
                if let Some(k) = secant {
                    next.slope_per_s = Some(k / h);
                }
            }
        } else {
            next.alpha = start_alpha;
        }
        Ok((state, exit, alpha))
    }

    /// Whether the sliding mode holds at the current frame (the end of a slide with weight
    /// `alpha`, on the surface or not): `None`, or how it ends.
    fn exit_at(&mut self, alpha: f64, on: bool, s: f64) -> Result<Option<SlideExit>, Halt> {
        let sl = self.sliding.expect("sliding");
        // Another edge of A or B.
        for (b, skip) in [(sl.a, sl.e1), (sl.b, sl.e2)] {
            for &e in &self.code.behaviours[b.index()].edges {
                if e == skip {
                    continue;
                }
                let ce = &self.code.edges[e.index()];
                ce.guard
                    .run_loaded(&mut self.frame)
                    .map_err(|t| self.trap(t))?;
                if self.frame[ce.guard_out as usize] != 0.0 {
                    return Ok(Some(SlideExit::Edge(e)));
                }
            }
        }
        if !on {
            // No convex combination keeps the state on the surface over the step.
            let into = if s * sl.side_a > 0.0 { sl.a } else { sl.b };
            return Ok(Some(SlideExit::Into(into)));
        }
        if alpha > 1.0 + ALPHA_SLACK {
            return Ok(Some(SlideExit::Into(sl.a)));
        }
        if alpha < -ALPHA_SLACK {
            return Ok(Some(SlideExit::Into(sl.b)));
        }
        let Some((sa, sb)) = self.normals_now() else {
            return Ok(Some(SlideExit::Into(sl.a)));
        };
        self.sliding.as_mut().expect("sliding").sigma = Some((sa, sb));
        if sa * sl.side_a >= 0.0 {
            return Ok(Some(SlideExit::Into(sl.a)));
        }
        if sb * sl.side_a <= 0.0 {
            return Ok(Some(SlideExit::Into(sl.b)));
        }
        Ok(None)
    }

    /// One sliding interval of the step, up to `t_next` or to where the mode ends (located by
    /// bisection to `event_tol`); then, if it ended, the state leaves it. Returns whether the
    /// run is at rest.
    pub(super) fn slide_step(
        &mut self,
        t_next: f64,
        obs: &mut impl Observer<P::State>,
    ) -> Result<bool, Halt> {
        let tol = self.options.event_tol_s;
        let h = t_next - self.t;
        let (t0, dwell0) = self.interval_start();
        // A's and B's outputs here are in `scratch` (from the slide's start or the last step's
        // end), and so are σ_A and σ_B when the last step ended here.
        let cached = self.sliding.expect("sliding").sigma;
        let sigma = cached.or_else(|| self.normals_now()).unwrap_or((-1.0, 1.0));
        let (mut s_hi, mut exit, mut used) = self.slide_over(t0, dwell0, h, sigma, true)?;
        let mut h_hi = h;
        // The last time before the step's end at which the mode held, when it ends there.
        let mut event_lo = None;
        if exit.is_some() {
            let mut lo = 0.0;
            while h_hi - lo > tol {
                let mid = 0.5 * (lo + h_hi);
                if mid <= lo || mid >= h_hi {
                    break;
                }
                let (_, ex, _) = self.slide_over(t0, dwell0, mid, sigma, false)?;
                if ex.is_some() {
                    h_hi = mid;
                    exit = ex;
                } else {
                    lo = mid;
                }
            }
            let (s, ex, a) = self.slide_over(t0, dwell0, h_hi, sigma, false)?;
            (s_hi, used) = (s, a);
            exit = ex.or(exit);
            event_lo = Some(lo);
        }
        // Ranges along the step's path: flowed again (to locate a value that left its range)
        // with the weight its last flow had, then back to the weight the next step starts from.
        let next = self.sliding.expect("sliding").alpha;
        self.sliding.as_mut().expect("sliding").alpha = used;
        self.find_excursions(h_hi);
        let located = self.locate_ranges((t0, dwell0, h_hi), (event_lo, None), obs);
        self.sliding.as_mut().expect("sliding").alpha = next;
        located?;
        self.plant_state = s_hi;
        self.t = t0 + h_hi;
        self.dwell = dwell0 + h_hi;
        self.set_clock();
        self.flowing = false;
        match exit {
            None => {
                // The outputs sent over the next step: the combination at the new state.
                self.mix_outputs()?;
                Ok(false)
            }
            Some(exit) => {
                self.leave(exit, obs)?;
                self.settle(obs)
            }
        }
    }

    /// Ends the sliding mode with `exit` at the current instant.
    pub(super) fn leave(
        &mut self,
        exit: SlideExit,
        obs: &mut impl Observer<P::State>,
    ) -> Result<(), Halt> {
        let Some(sl) = self.sliding.take() else {
            return Ok(());
        };
        let interval = SlideInterval {
            behaviours: [sl.a, sl.b],
            edges: [sl.e1, sl.e2],
            t_start_s: sl.t_start,
            t_end_s: self.t,
            exit,
        };
        self.summary.events += 1;
        obs.event(&Event::SlideEnd(interval.clone()));
        self.summary.slides.push(interval);
        self.behaviour = sl.a;
        match exit {
            SlideExit::Into(b) if b == sl.b => self.fire(sl.e1, obs)?,
            SlideExit::Edge(e) => {
                let from = match self.model.edges[e.index()].source {
                    Source::Behaviour(f) => f,
                    Source::Any => sl.a,
                };
                if from == sl.b {
                    // Through B: the run enters B on the surface, then leaves by `e`.
                    self.fire(sl.e1, obs)?;
                }
                self.fire(e, obs)?;
            }
            _ => {}
        }
        Ok(())
    }
}
