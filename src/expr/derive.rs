//! Exact differentiation. Derivatives are memoised per (node, parameter) in
//! the graph and built with the simplifying constructors, and the rules reuse
//! the node being differentiated where they can (d(a/b) uses a/b itself), so a
//! derivative adds a bounded number of nodes per original node.

use super::{BinaryFn, Graph, Node, NodeId, Param, UnaryFn};

impl Graph {
    /// ∂root/∂p.
    pub fn derivative(&mut self, root: NodeId, p: Param) -> NodeId {
        for id in self.reachable(&[root]) {
            if self.derivatives.contains_key(&(id, p)) {
                continue;
            }
            let d = self.derive_node(id, p);
            self.derivatives.insert((id, p), d);
        }
        self.derivatives[&(root, p)]
    }

    /// The derivative of one node, given those of its operands.
    fn derive_node(&mut self, id: NodeId, p: Param) -> NodeId {
        let d = |g: &Graph, x: NodeId| g.derivatives[&(x, p)];
        match self.node(id) {
            Node::Const(_) => self.constant(0.0),
            Node::Param(q) => self.constant(if q == p { 1.0 } else { 0.0 }),
            Node::Unary(f, a) => {
                let da = d(self, a);
                if self.as_const(da) == Some(0.0) {
                    return da;
                }
                let factor = match f {
                    UnaryFn::Neg => return self.neg(da),
                    UnaryFn::Sqrt => {
                        // d sqrt(a) = a' / (2 sqrt(a))
                        let two = self.constant(2.0);
                        let denom = self.mul(two, id);
                        return self.div(da, denom);
                    }
                    UnaryFn::Exp => id,
                    UnaryFn::Ln => return self.div(da, a),
                    UnaryFn::Sin => self.unary(UnaryFn::Cos, a),
                    UnaryFn::Cos => {
                        let s = self.unary(UnaryFn::Sin, a);
                        self.neg(s)
                    }
                    UnaryFn::Tan => {
                        // 1 + tan²(a)
                        let one = self.constant(1.0);
                        let sq = self.mul(id, id);
                        self.add(one, sq)
                    }
                    UnaryFn::Asin | UnaryFn::Acos => {
                        // ±1 / sqrt(1 - a²)
                        let one = self.constant(1.0);
                        let sq = self.mul(a, a);
                        let r = self.sub(one, sq);
                        let root = self.unary(UnaryFn::Sqrt, r);
                        let q = self.div(da, root);
                        return if f == UnaryFn::Asin { q } else { self.neg(q) };
                    }
                    UnaryFn::Atan => {
                        let one = self.constant(1.0);
                        let sq = self.mul(a, a);
                        let r = self.add(one, sq);
                        return self.div(da, r);
                    }
                    UnaryFn::Abs => self.unary(UnaryFn::Sign, a),
                    UnaryFn::Sign => return self.constant(0.0),
                };
                self.mul(factor, da)
            }
            Node::Binary(f, a, b) => {
                let (da, db) = (d(self, a), d(self, b));
                match f {
                    BinaryFn::Add => self.add(da, db),
                    BinaryFn::Sub => self.sub(da, db),
                    BinaryFn::Mul => {
                        let x = self.mul(da, b);
                        let y = self.mul(a, db);
                        self.add(x, y)
                    }
                    BinaryFn::Div => {
                        // (a' - (a/b) b') / b
                        let q = self.mul(id, db);
                        let n = self.sub(da, q);
                        self.div(n, b)
                    }
                    BinaryFn::Pow => self.derive_pow(a, b, da),
                    BinaryFn::RealPow => self.derive_real_pow(id, a, b, da, db),
                    BinaryFn::Atan2 => {
                        // atan2(y, x)' = (x y' - y x') / (x² + y²)
                        let xy = self.mul(b, da);
                        let yx = self.mul(a, db);
                        let n = self.sub(xy, yx);
                        let aa = self.mul(a, a);
                        let bb = self.mul(b, b);
                        let r = self.add(aa, bb);
                        self.div(n, r)
                    }
                }
            }
        }
    }

    /// (a^c)' for a constant c.
    fn derive_pow(&mut self, a: NodeId, b: NodeId, da: NodeId) -> NodeId {
        let c = self.as_const(b).expect("a power's exponent is constant");
        // c a^(c-1) a', defined for a negative base when c is an integer.
        let cm1 = self.constant(c - 1.0);
        let lower = self.binary(BinaryFn::Pow, a, cm1);
        let k = self.constant(c);
        let f = self.mul(k, lower);
        self.mul(f, da)
    }

    /// (a^b)' of a real power `id`: a^b ln a b' + b a^(b-1) a' (NaN where
    /// a < 0, as the power is). The second term is a power of its own, not
    /// a^b a'/a, so where a face fixes b it is 0 at a = 0 for b > 1.
    fn derive_real_pow(
        &mut self,
        id: NodeId,
        a: NodeId,
        b: NodeId,
        da: NodeId,
        db: NodeId,
    ) -> NodeId {
        let ln_a = self.unary(UnaryFn::Ln, a);
        let x = self.mul(db, ln_a);
        let x = self.mul(id, x);
        let one = self.constant(1.0);
        let bm1 = self.sub(b, one);
        let lower = self.binary(BinaryFn::RealPow, a, bm1);
        let y = self.mul(b, lower);
        let y = self.mul(y, da);
        self.add(x, y)
    }
}
