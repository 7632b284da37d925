//! Small dense networks with hand-written backpropagation, and Adam.
//!
//! The learners need 2–3 layer perceptrons of 64–256 units and nothing else, so this
//! is a flat parameter vector, matrixmultiply's product (one thread, hence
//! deterministic) and the chain rule written out. A flat vector makes Adam, the
//! target networks' soft update and the checkpoints one loop each. A batch is a
//! matrix with one sample per column.
//!
//! The products call matrixmultiply directly rather than through nalgebra's `*`:
//! nalgebra falls back to a scalar loop whenever a side is 5 or less, which is every
//! product of a critic's single output or an actor's three, and that loop cost more
//! than all the 64-wide products together.

use nalgebra::DMatrix;
use rand::rngs::Xoshiro256PlusPlus;
use rand::RngExt;

/// A layer's nonlinearity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Activation {
    Relu,
    Tanh,
    Identity,
}

impl Activation {
    fn apply(self, z: &mut DMatrix<f64>) {
        match self {
            Activation::Relu => z.apply(|v| *v = v.max(0.0)),
            Activation::Tanh => z.apply(|v| *v = v.tanh()),
            Activation::Identity => {}
        }
    }

    /// Multiplies `d` (∂L/∂output) by the derivative, given the layer's output `y`.
    fn back(self, y: &DMatrix<f64>, d: &mut DMatrix<f64>) {
        match self {
            // Plain slices and a select rather than a branch, so that the loop vectorises.
            Activation::Relu => {
                for (g, y) in d.as_mut_slice().iter_mut().zip(y.as_slice()) {
                    *g = if *y > 0.0 { *g } else { 0.0 };
                }
            }
            Activation::Tanh => {
                for (g, y) in d.as_mut_slice().iter_mut().zip(y.as_slice()) {
                    *g *= 1.0 - y * y;
                }
            }
            Activation::Identity => {}
        }
    }
}

/// A multilayer perceptron: `sizes[0]` inputs, `sizes.last()` outputs.
#[derive(Clone, Debug, PartialEq)]
pub struct Mlp {
    pub sizes: Vec<usize>,
    pub hidden: Activation,
    pub output: Activation,
    /// Per layer: the weights (outputs × inputs, column-major), then the biases.
    pub params: Vec<f64>,
}

/// What the forward pass keeps for the backward one: every layer's output, input first.
pub struct Tape {
    outs: Vec<DMatrix<f64>>,
}

impl Tape {
    pub fn output(&self) -> &DMatrix<f64> {
        self.outs.last().expect("a network has layers")
    }
}

impl Mlp {
    /// Weights and biases uniform in ±1/√fan-in (the common default), except the last
    /// layer's, uniform in ±`last_scale` so that a fresh policy or critic starts near 0.
    pub fn new(
        sizes: &[usize],
        hidden: Activation,
        output: Activation,
        last_scale: f64,
        rng: &mut Xoshiro256PlusPlus,
    ) -> Mlp {
        assert!(sizes.len() >= 2, "a network needs an input and an output size");
        let mut params = Vec::with_capacity(Self::count(sizes));
        for (l, w) in sizes.windows(2).enumerate() {
            let last = l + 2 == sizes.len();
            let bound = if last { last_scale } else { 1.0 / (w[0] as f64).sqrt() };
            for _ in 0..w[0] * w[1] + w[1] {
                params.push(rng.random_range(-bound..=bound));
            }
        }
        Mlp { sizes: sizes.to_vec(), hidden, output, params }
    }

    /// The number of parameters of a network of these sizes.
    pub fn count(sizes: &[usize]) -> usize {
        sizes.windows(2).map(|w| w[0] * w[1] + w[1]).sum()
    }

    pub fn inputs(&self) -> usize {
        self.sizes[0]
    }

    pub fn outputs(&self) -> usize {
        *self.sizes.last().expect("a network has layers")
    }

    /// Where layer l's weights (outputs × inputs, column-major, then its biases) start
    /// in `params`, and its input and output sizes.
    pub fn layer(&self, l: usize) -> (usize, usize, usize) {
        let off: usize = self.sizes.windows(2).take(l).map(|w| w[0] * w[1] + w[1]).sum();
        (off, self.sizes[l], self.sizes[l + 1])
    }

    fn activation(&self, l: usize) -> Activation {
        if l + 2 == self.sizes.len() {
            self.output
        } else {
            self.hidden
        }
    }

    /// The outputs for a batch (inputs × batch).
    pub fn forward(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        self.forward_tape(x).outs.pop().expect("a network has layers")
    }

    /// The outputs for one input.
    pub fn forward_one(&self, x: &[f64]) -> Vec<f64> {
        self.forward(&DMatrix::from_column_slice(x.len(), 1, x)).as_slice().to_vec()
    }

    pub fn forward_tape(&self, x: &DMatrix<f64>) -> Tape {
        assert_eq!(x.nrows(), self.inputs(), "input size");
        let batch = x.ncols();
        let mut outs = vec![x.clone()];
        for l in 0..self.sizes.len() - 1 {
            let (off, n_in, n_out) = self.layer(l);
            let (w, b) = self.params[off..off + n_in * n_out + n_out].split_at(n_in * n_out);
            // z starts as the bias in every column, then z += W·x.
            let mut z = DMatrix::from_fn(n_out, batch, |i, _| b[i]);
            let input = outs.last().expect("input");
            gemm((n_out, n_in, batch), (w, 1, n_out), (input.as_slice(), 1, n_in), z.as_mut_slice(), n_out);
            self.activation(l).apply(&mut z);
            outs.push(z);
        }
        Tape { outs }
    }

    /// Adds ∂L/∂params to `grad` for ∂L/∂output `dout`, and returns ∂L/∂input.
    pub fn backward(&self, tape: &Tape, dout: &DMatrix<f64>, grad: &mut [f64]) -> DMatrix<f64> {
        assert_eq!(grad.len(), self.params.len(), "gradient size");
        let batch = dout.ncols();
        let mut d = dout.clone();
        for l in (0..self.sizes.len() - 1).rev() {
            let (off, n_in, n_out) = self.layer(l);
            self.activation(l).back(&tape.outs[l + 1], &mut d);
            let x = &tape.outs[l];
            let (gw, gb) = grad[off..off + n_in * n_out + n_out].split_at_mut(n_in * n_out);
            // ∂L/∂W += d·xᵀ (xᵀ read through x's strides), ∂L/∂b += d's row sums.
            gemm((n_out, batch, n_in), (d.as_slice(), 1, n_out), (x.as_slice(), n_in, 1), gw, n_out);
            // Row sums a column at a time: the storage order, which vectorises.
            let mut sums = vec![0.0; n_out];
            for col in d.as_slice().chunks_exact(n_out) {
                for (s, v) in sums.iter_mut().zip(col) {
                    *s += v;
                }
            }
            for (g, s) in gb.iter_mut().zip(sums) {
                *g += s;
            }
            // ∂L/∂x = Wᵀ·d.
            let w = &self.params[off..off + n_in * n_out];
            let mut dx = DMatrix::zeros(n_in, batch);
            gemm((n_in, n_out, batch), (w, n_out, 1), (d.as_slice(), 1, n_out), dx.as_mut_slice(), n_in);
            d = dx;
        }
        d
    }
}

/// c += A·B for column-major c (m × n, leading dimension `ldc`), with A (m × k) and B
/// (k × n) given as slices with their row and column strides.
fn gemm(
    (m, k, n): (usize, usize, usize),
    (a, rsa, csa): (&[f64], usize, usize),
    (b, rsb, csb): (&[f64], usize, usize),
    c: &mut [f64],
    ldc: usize,
) {
    // The strides must stay inside the slices, which is what makes the call sound.
    let last = |rows: usize, cols: usize, rs: usize, cs: usize| (rows.max(1) - 1) * rs + (cols.max(1) - 1) * cs;
    assert!(m * k == 0 || last(m, k, rsa, csa) < a.len(), "A out of bounds");
    assert!(k * n == 0 || last(k, n, rsb, csb) < b.len(), "B out of bounds");
    assert!(m * n == 0 || last(m, n, 1, ldc) < c.len(), "C out of bounds");
    // SAFETY: every element the product reads or writes lies inside its slice (checked
    // above), and c does not alias a or b (a shared and a unique borrow).
    unsafe {
        matrixmultiply::dgemm(
            m,
            k,
            n,
            1.0,
            a.as_ptr(),
            rsa as isize,
            csa as isize,
            b.as_ptr(),
            rsb as isize,
            csb as isize,
            1.0,
            c.as_mut_ptr(),
            1,
            ldc as isize,
        );
    }
}

/// Adam (Kingma & Ba), with the bias-corrected moments.
#[derive(Clone, Debug, PartialEq)]
pub struct Adam {
    pub lr: f64,
    pub beta1: f64,
    pub beta2: f64,
    pub eps: f64,
    pub m: Vec<f64>,
    pub v: Vec<f64>,
    pub t: u64,
}

impl Adam {
    pub fn new(n: usize, lr: f64) -> Adam {
        Adam { lr, beta1: 0.9, beta2: 0.999, eps: 1e-8, m: vec![0.0; n], v: vec![0.0; n], t: 0 }
    }

    /// One descent step along `grad`.
    pub fn step(&mut self, params: &mut [f64], grad: &[f64]) {
        self.t += 1;
        let c1 = 1.0 - self.beta1.powi(self.t as i32);
        let c2 = 1.0 - self.beta2.powi(self.t as i32);
        for i in 0..params.len() {
            self.m[i] = self.beta1 * self.m[i] + (1.0 - self.beta1) * grad[i];
            self.v[i] = self.beta2 * self.v[i] + (1.0 - self.beta2) * grad[i] * grad[i];
            params[i] -= self.lr * (self.m[i] / c1) / ((self.v[i] / c2).sqrt() + self.eps);
        }
    }
}

/// Polyak averaging of a target network: target ← τ·source + (1 − τ)·target.
pub fn soft_update(target: &mut [f64], source: &[f64], tau: f64) {
    for (t, s) in target.iter_mut().zip(source) {
        *t = tau * s + (1.0 - tau) * *t;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn rng() -> Xoshiro256PlusPlus {
        Xoshiro256PlusPlus::seed_from_u64(7)
    }

    /// L = Σ c ⊙ f(x): its gradient is what backward gives for dout = c.
    fn loss(net: &Mlp, x: &DMatrix<f64>, c: &DMatrix<f64>) -> f64 {
        net.forward(x).component_mul(c).sum()
    }

    fn check_gradients(hidden: Activation, output: Activation) {
        let mut r = rng();
        let net = Mlp::new(&[5, 7, 6, 3], hidden, output, 0.5, &mut r);
        let x = DMatrix::from_fn(5, 4, |_, _| r.random_range(-1.0..1.0));
        let c = DMatrix::from_fn(3, 4, |_, _| r.random_range(-1.0..1.0));
        let tape = net.forward_tape(&x);
        let mut grad = vec![0.0; net.params.len()];
        let dx = net.backward(&tape, &c, &mut grad);
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        for (i, gi) in grad.iter().enumerate() {
            let (mut up, mut down) = (net.clone(), net.clone());
            up.params[i] += h;
            down.params[i] -= h;
            let fd = (loss(&up, &x, &c) - loss(&down, &x, &c)) / (2.0 * h);
            worst = worst.max((fd - gi).abs() / (1.0 + fd.abs()));
        }
        for i in 0..x.len() {
            let (mut up, mut down) = (x.clone(), x.clone());
            up[i] += h;
            down[i] -= h;
            let fd = (loss(&net, &up, &c) - loss(&net, &down, &c)) / (2.0 * h);
            worst = worst.max((fd - dx[i]).abs() / (1.0 + fd.abs()));
        }
        assert!(worst < 1e-7, "{hidden:?}/{output:?}: worst gradient error {worst:e}");
    }

    #[test]
    fn gradients_match_finite_differences() {
        // ReLU's kink is met with probability 0 at these random points.
        check_gradients(Activation::Relu, Activation::Identity);
        check_gradients(Activation::Relu, Activation::Tanh);
        check_gradients(Activation::Tanh, Activation::Identity);
    }

    #[test]
    fn adam_minimises_a_quadratic() {
        // f(p) = Σ (p_i − i)², gradient 2(p − i): Adam must reach the minimum.
        let mut p = vec![0.0; 4];
        let mut adam = Adam::new(4, 0.05);
        for _ in 0..2000 {
            let g: Vec<f64> = p.iter().enumerate().map(|(i, v)| 2.0 * (v - i as f64)).collect();
            adam.step(&mut p, &g);
        }
        for (i, v) in p.iter().enumerate() {
            assert!((v - i as f64).abs() < 1e-3, "{p:?}");
        }
    }

    #[test]
    fn first_adam_step_is_lr_along_the_sign() {
        // With bias correction the first step is lr·g/(|g| + eps): a known identity.
        let mut p = vec![1.0, 1.0];
        let mut adam = Adam::new(2, 0.1);
        adam.step(&mut p, &[3.0, -0.5]);
        let want = [1.0 - 0.1 * 3.0 / (3.0 + 1e-8), 1.0 + 0.1 * 0.5 / (0.5 + 1e-8)];
        assert!((p[0] - want[0]).abs() < 1e-14 && (p[1] - want[1]).abs() < 1e-14, "{p:?}");
    }

    #[test]
    fn a_network_learns_a_smooth_function() {
        // Regression of sin on [−π, π]: the fit must fall well below the variance.
        let mut r = rng();
        let mut net = Mlp::new(&[1, 32, 32, 1], Activation::Tanh, Activation::Identity, 0.1, &mut r);
        let mut adam = Adam::new(net.params.len(), 1e-2);
        let x = DMatrix::from_fn(1, 64, |_, j| -3.1 + 6.2 * j as f64 / 63.0);
        let y = x.map(f64::sin);
        for _ in 0..1500 {
            let tape = net.forward_tape(&x);
            let d = (tape.output() - &y) * (2.0 / 64.0);
            let mut g = vec![0.0; net.params.len()];
            net.backward(&tape, &d, &mut g);
            adam.step(&mut net.params, &g);
        }
        let mse = (net.forward(&x) - &y).map(|v| v * v).mean();
        assert!(mse < 1e-3, "mse {mse}");
    }
}
