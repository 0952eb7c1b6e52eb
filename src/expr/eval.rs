//! Evaluation in f64. A [`Tape`] is the reachable part of the graph for a set
//! of outputs, flattened in arena order, so repeated evaluation (Newton steps,
//! pixels) walks a short array instead of the graph.

use super::interval::Interval;
use super::{BinaryFn, Graph, Node, NodeId, Param};

/// One computed node: its operation on earlier slots. The commonest
/// arithmetic has its own variants, so the hot loop dispatches once.
#[derive(Clone, Copy, Debug)]
enum Op {
    Add(u32, u32),
    Sub(u32, u32),
    Mul(u32, u32),
    /// A power whose exponent is not a constant: [`super::real_pow`].
    RealPow(u32, u32),
    Unary(super::UnaryFn, u32),
    Binary(super::BinaryFn, u32, u32),
}

/// The outputs of a graph flattened into a list of operations, for evaluating
/// them many times.
#[derive(Clone, Debug)]
pub struct Tape {
    /// Every slot's starting value: constants in place, parameters and
    /// computed nodes filled in by each evaluation.
    init: Vec<f64>,
    params: Vec<(u32, Param)>,
    /// Computed nodes in arena (topological) order, each with its slot.
    ops: Vec<(u32, Op)>,
    outputs: Vec<u32>,
}

impl Tape {
    /// Flattens the part of `graph` that `outputs` depend on, in arena order.
    pub fn new(graph: &Graph, outputs: &[NodeId]) -> Tape {
        let order = graph.reachable(outputs);
        let mut slot = vec![u32::MAX; graph.len()];
        let mut init = Vec::with_capacity(order.len());
        let (mut params, mut ops) = (Vec::new(), Vec::new());
        for (i, id) in order.iter().enumerate() {
            let i = i as u32;
            slot[id.index()] = i;
            init.push(0.0);
            match graph.node(*id) {
                Node::Const(bits) => init[i as usize] = f64::from_bits(bits),
                Node::Param(p) => params.push((i, p)),
                Node::Unary(f, a) => ops.push((i, Op::Unary(f, slot[a.index()]))),
                Node::Binary(f, a, b) => {
                    let (a, b) = (slot[a.index()], slot[b.index()]);
                    ops.push((
                        i,
                        match f {
                            BinaryFn::Add => Op::Add(a, b),
                            BinaryFn::Sub => Op::Sub(a, b),
                            BinaryFn::Mul => Op::Mul(a, b),
                            BinaryFn::RealPow => Op::RealPow(a, b),
                            _ => Op::Binary(f, a, b),
                        },
                    ));
                }
            }
        }
        let outputs = outputs.iter().map(|o| slot[o.index()]).collect();
        Tape {
            init,
            params,
            ops,
            outputs,
        }
    }

    /// Number of nodes, the cost of one evaluation.
    pub fn len(&self) -> usize {
        self.init.len()
    }

    /// Whether the tape has no nodes, which happens only without outputs.
    pub fn is_empty(&self) -> bool {
        self.init.is_empty()
    }

    /// Evaluates at `params` (u, v, w), writing one value per output into `out`.
    /// `scratch` is reused between calls to avoid allocation.
    pub fn eval_into(&self, params: [f64; 3], scratch: &mut Vec<f64>, out: &mut [f64]) {
        scratch.clear();
        scratch.extend_from_slice(&self.init);
        let v = scratch.as_mut_slice();
        for &(i, p) in &self.params {
            v[i as usize] = params[p as usize];
        }
        for &(i, op) in &self.ops {
            v[i as usize] = match op {
                Op::Add(a, b) => v[a as usize] + v[b as usize],
                Op::Sub(a, b) => v[a as usize] - v[b as usize],
                Op::Mul(a, b) => v[a as usize] * v[b as usize],
                Op::Unary(f, a) => f.apply(v[a as usize]),
                Op::RealPow(a, b) => super::real_pow(v[a as usize], v[b as usize]),
                Op::Binary(f, a, b) => f.apply(v[a as usize], v[b as usize]),
            };
        }
        for (o, &s) in out.iter_mut().zip(&self.outputs) {
            *o = v[s as usize];
        }
    }

    /// Every value each output takes while (u, v, w) range over `params`,
    /// in interval arithmetic, one interval per output into `out`.
    pub fn eval_intervals(
        &self,
        params: [Interval; 3],
        scratch: &mut Vec<Interval>,
        out: &mut [Interval],
    ) {
        scratch.clear();
        scratch.extend(self.init.iter().map(|&c| Interval::point(c)));
        let v = scratch.as_mut_slice();
        for &(i, p) in &self.params {
            v[i as usize] = params[p as usize];
        }
        for &(i, op) in &self.ops {
            let at = |s: u32| v[s as usize];
            let value = match op {
                Op::Add(a, b) => at(a) + at(b),
                Op::Sub(a, b) => at(a) - at(b),
                Op::Mul(a, b) => at(a) * at(b),
                Op::Unary(f, a) => at(a).unary(f),
                Op::RealPow(a, b) => at(a).binary(BinaryFn::RealPow, at(b), false),
                Op::Binary(f, a, b) => at(a).binary(f, at(b), true),
            };
            v[i as usize] = value;
        }
        for (o, &s) in out.iter_mut().zip(&self.outputs) {
            *o = v[s as usize];
        }
    }

    /// After [`Tape::eval_into`] filled `values` (its scratch): whether a
    /// step overflowed, infinite from finite, non-zero operands (`exp(800)`,
    /// `1e200 * 1e200`), unlike a pole, whose operand is zero (`1/u`,
    /// `ln(u)` at u = 0).
    pub fn overflowed(&self, values: &[f64]) -> bool {
        let usable = |s: u32| {
            let x = values[s as usize];
            x.is_finite() && x != 0.0
        };
        self.ops.iter().any(|&(i, op)| {
            values[i as usize].is_infinite()
                && match op {
                    Op::Add(a, b)
                    | Op::Sub(a, b)
                    | Op::Mul(a, b)
                    | Op::RealPow(a, b)
                    | Op::Binary(_, a, b) => usable(a) && usable(b),
                    Op::Unary(_, a) => usable(a),
                }
        })
    }

    /// Evaluates at `params` (u, v, w), one value per output; allocates, unlike
    /// [`Tape::eval_into`].
    pub fn eval(&self, params: [f64; 3]) -> Vec<f64> {
        let mut out = vec![0.0; self.outputs.len()];
        self.eval_into(params, &mut Vec::with_capacity(self.init.len()), &mut out);
        out
    }
}

impl Graph {
    /// Evaluates one node at `params` (u, v, w).
    pub fn eval(&self, root: NodeId, params: [f64; 3]) -> f64 {
        Tape::new(self, &[root]).eval(params)[0]
    }
}
