//! Evaluation in f64. A [`Tape`] is the reachable part of the graph for a set
//! of outputs, flattened in arena order, so repeated evaluation (Newton steps,
//! pixels) walks a short array instead of the graph.

use super::{Graph, Node, NodeId, Param};

#[derive(Clone, Copy, Debug)]
enum Op {
    Const(f64),
    Param(Param),
    Unary(super::UnaryFn, u32),
    Binary(super::BinaryFn, u32, u32),
}

#[derive(Clone, Debug)]
pub struct Tape {
    ops: Vec<Op>,
    outputs: Vec<u32>,
}

impl Tape {
    pub fn new(graph: &Graph, outputs: &[NodeId]) -> Tape {
        let order = graph.reachable(outputs);
        let mut slot = vec![u32::MAX; graph.len()];
        let mut ops = Vec::with_capacity(order.len());
        for (i, id) in order.iter().enumerate() {
            slot[id.index()] = i as u32;
            ops.push(match graph.node(*id) {
                Node::Const(bits) => Op::Const(f64::from_bits(bits)),
                Node::Param(p) => Op::Param(p),
                Node::Unary(f, a) => Op::Unary(f, slot[a.index()]),
                Node::Binary(f, a, b) => Op::Binary(f, slot[a.index()], slot[b.index()]),
            });
        }
        let outputs = outputs.iter().map(|o| slot[o.index()]).collect();
        Tape { ops, outputs }
    }

    /// Number of operations, the cost of one evaluation.
    pub fn len(&self) -> usize {
        self.ops.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }

    /// Evaluates at `params` (u, v, w), writing one value per output into `out`.
    /// `scratch` is reused between calls to avoid allocation.
    pub fn eval_into(&self, params: [f64; 3], scratch: &mut Vec<f64>, out: &mut [f64]) {
        scratch.clear();
        for op in &self.ops {
            let value = match *op {
                Op::Const(c) => c,
                Op::Param(p) => params[p as usize],
                Op::Unary(f, a) => f.apply(scratch[a as usize]),
                Op::Binary(f, a, b) => f.apply(scratch[a as usize], scratch[b as usize]),
            };
            scratch.push(value);
        }
        for (o, &s) in out.iter_mut().zip(&self.outputs) {
            *o = scratch[s as usize];
        }
    }

    pub fn eval(&self, params: [f64; 3]) -> Vec<f64> {
        let mut out = vec![0.0; self.outputs.len()];
        self.eval_into(params, &mut Vec::with_capacity(self.ops.len()), &mut out);
        out
    }
}

impl Graph {
    /// Evaluates one node at `params` (u, v, w).
    pub fn eval(&self, root: NodeId, params: [f64; 3]) -> f64 {
        Tape::new(self, &[root]).eval(params)[0]
    }
}
