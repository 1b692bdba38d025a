//! A 1 kHz joint-position interface's checks, written independently of the library: each command is
//! judged by backward differences of consecutive commands, from rest before the first one,
//!
//! v_k = (q_k − q_{k−1})/dt,  a_k = (v_k − v_{k−1})/dt,  j_k = (a_k − a_{k−1})/dt,
//!
//! against the position range and the velocity, acceleration and jerk limits (∞: none), with no
//! tolerance.

/// The limits a command stream is judged against, and the last three commands.
#[derive(Debug, Clone)]
pub struct RateCheck {
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    pub velocity: Vec<f64>,
    pub acceleration: Vec<f64>,
    pub jerk: Vec<f64>,
    pub dt: f64,
    /// `q_{k−1}`, `q_{k−2}`, `q_{k−3}` (all `q0` at rest before the first command).
    history: [Vec<f64>; 3],
    /// Commands checked so far.
    pub commands: usize,
    /// The largest ratios seen: velocity, acceleration, jerk (over the joints with a limit).
    pub worst: [f64; 3],
}

impl RateCheck {
    /// A check of the stream that starts at rest at `q0`.
    pub fn new(b: &elude::control::Bounds, dt: f64, q0: &[f64]) -> Self {
        RateCheck {
            lower: b.lower.clone(),
            upper: b.upper.clone(),
            velocity: b.velocity.clone(),
            acceleration: b.acceleration.clone(),
            jerk: b.jerk.clone(),
            dt,
            history: [q0.to_vec(), q0.to_vec(), q0.to_vec()],
            commands: 0,
            worst: [0.0; 3],
        }
    }

    /// Judges the next command; `Err` names the first broken limit.
    pub fn command(&mut self, q: &[f64]) -> Result<(), String> {
        let dt = self.dt;
        let [q1, q2, q3] = &self.history;
        let mut broken = None;
        for i in 0..q.len() {
            let v = (q[i] - q1[i]) / dt;
            let v1 = (q1[i] - q2[i]) / dt;
            let v2 = (q2[i] - q3[i]) / dt;
            let a = (v - v1) / dt;
            let a1 = (v1 - v2) / dt;
            let j = (a - a1) / dt;
            let limits = [self.velocity[i], self.acceleration[i], self.jerk[i]];
            for (w, (x, l)) in self.worst.iter_mut().zip([v, a, j].iter().zip(limits)) {
                if l.is_finite() {
                    *w = w.max(x.abs() / l);
                }
            }
            if broken.is_some() {
                continue;
            }
            if !q[i].is_finite() {
                broken = Some(format!("joint {i}: q = {}", q[i]));
            } else if q[i] < self.lower[i] || q[i] > self.upper[i] {
                broken =
                    Some(format!("joint {i}: q = {} outside [{}, {}]", q[i], self.lower[i], self.upper[i]));
            } else if v.abs() > self.velocity[i] {
                broken = Some(format!("joint {i}: velocity {v} over {}", self.velocity[i]));
            } else if a.abs() > self.acceleration[i] {
                broken = Some(format!("joint {i}: acceleration {a} over {}", self.acceleration[i]));
            } else if j.abs() > self.jerk[i] {
                broken = Some(format!("joint {i}: jerk {j} over {}", self.jerk[i]));
            }
        }
        self.history.rotate_right(1);
        self.history[0].copy_from_slice(q);
        self.commands += 1;
        match broken {
            Some(b) => Err(format!("command {}: {b}", self.commands)),
            None => Ok(()),
        }
    }
}
