//! The planner core's slip estimates: a checked confident estimate selects
//! the window's curve, and the residual drives model mismatch with
//! hysteresis in sim time.

use super::PlannerCore;
use super::rejection::Rejection;
use slipnav_interfaces::{ESTIMATE_CONFIDENT, SlipEstimate};

impl PlannerCore {
    /// A slip estimate: a confident one selects the window's curve while fresh.
    pub(super) fn on_estimate(
        &mut self,
        origin: u128,
        estimate: &SlipEstimate,
        received_ns: u64,
    ) -> Result<(), Rejection> {
        if let Err(reason) = self.check_estimate(origin, estimate, received_ns) {
            self.count_rejection(reason);
            self.rejected_estimates_in_row = self.rejected_estimates_in_row.saturating_add(1);
            return Err(reason);
        }
        self.rejected_estimates_in_row = 0;
        self.estimate_seqs.set(origin, estimate.stamp.seq);
        self.estimate_seq = estimate.stamp.seq;
        self.estimator_alive_ns = self.estimator_alive_ns.max(received_ns);
        self.estimate_curve = usize::try_from(estimate.selected_curve)
            .ok()
            .filter(|_| estimate.status == ESTIMATE_CONFIDENT);
        self.estimate_at_ns = received_ns;
        self.track_mismatch(estimate);
        Ok(())
    }

    /// Model mismatch with hysteresis in sim time.
    pub(super) fn track_mismatch(&mut self, estimate: &SlipEstimate) {
        let t = estimate.stamp.sim_time_s;
        if !(t.is_finite() && estimate.residual.is_finite()) {
            return;
        }
        let above = estimate.residual.abs() > self.rules.mismatch_residual;
        if above {
            self.mismatch_clear_since_s = None;
            let since = *self.mismatch_since_s.get_or_insert(t);
            if !self.mismatch && t - since >= self.rules.mismatch_duration_s {
                self.set_mismatch(true);
            }
        } else {
            self.mismatch_since_s = None;
            let since = *self.mismatch_clear_since_s.get_or_insert(t);
            if self.mismatch && t - since >= self.rules.mismatch_duration_s {
                self.set_mismatch(false);
            }
        }
    }

    pub(super) fn set_mismatch(&mut self, on: bool) {
        self.mismatch = on;
        self.dirty = true;
        let kappa = if on {
            self.rules.mismatch_risk_std
        } else {
            self.traversability.cost().risk_std
        };
        if let (Some(dem), Some(planner)) = (self.dem.as_ref(), self.planner.as_mut()) {
            let _ = planner.set_risk_std(dem, kappa);
        }
    }
}
