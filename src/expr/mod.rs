//! The symbolic core: a hash-consed expression DAG over scalars.
//!
//! Nodes live in one arena and refer only to earlier nodes, so the arena order
//! is a topological order (evaluators and code generators rely on it). Every
//! constructor simplifies and folds before it interns, so a shared
//! subexpression exists exactly once. Points are triples of scalar nodes.

mod derive;
mod display;
mod eval;
pub mod interval;

pub use eval::Tape;

use std::collections::HashMap;

/// Index of a node in its [`Graph`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(u32);

impl NodeId {
    /// The node's position in the arena, for indexing per-node tables.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A point: one scalar node per coordinate.
pub type Vec3 = [NodeId; 3];

/// The solid's three parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Param {
    /// The first parameter, `u`.
    U = 0,
    /// The second parameter, `v`.
    V = 1,
    /// The third parameter, `w`.
    W = 2,
}

impl Param {
    /// The three parameters in order: u, v, w.
    pub const ALL: [Param; 3] = [Param::U, Param::V, Param::W];

    /// The parameter's name in the source.
    pub fn name(self) -> &'static str {
        ["u", "v", "w"][self as usize]
    }

    /// The parameter a source name stands for, if it is one.
    pub fn from_name(name: &str) -> Option<Param> {
        Param::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// A function of one scalar.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UnaryFn {
    /// Negation, `-x`.
    Neg,
    /// Square root.
    Sqrt,
    /// The exponential, `e^x`.
    Exp,
    /// Natural logarithm.
    Ln,
    /// Sine, in radians.
    Sin,
    /// Cosine, in radians.
    Cos,
    /// Tangent, in radians.
    Tan,
    /// Arcsine, in radians.
    Asin,
    /// Arccosine, in radians.
    Acos,
    /// Arctangent, in radians.
    Atan,
    /// Absolute value.
    Abs,
    /// Only produced by differentiating `abs`.
    Sign,
}

/// A function of two scalars.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BinaryFn {
    /// Sum, `a + b`.
    Add,
    /// Difference, `a - b`.
    Sub,
    /// Product, `a * b`.
    Mul,
    /// Quotient, `a / b`.
    Div,
    /// Power, `a^b`, with a constant exponent: see [`pow`].
    Pow,
    /// Power, `a^b`, with an exponent that varies: see [`real_pow`]. It
    /// stays one where substituting a parameter makes its exponent a
    /// constant (a face), so the face means what the solid does there
    /// (`Graph::binary` makes a power with a varying exponent this).
    RealPow,
    /// `atan2(y, x)`, the angle of the point (x, y), in radians.
    Atan2,
}

impl UnaryFn {
    /// Evaluates the function at `x` in f64; `Sign` is 0 at 0.
    pub fn apply(self, x: f64) -> f64 {
        match self {
            UnaryFn::Neg => -x,
            UnaryFn::Sqrt => x.sqrt(),
            UnaryFn::Exp => x.exp(),
            UnaryFn::Ln => x.ln(),
            UnaryFn::Sin => x.sin(),
            UnaryFn::Cos => x.cos(),
            UnaryFn::Tan => x.tan(),
            UnaryFn::Asin => x.asin(),
            UnaryFn::Acos => x.acos(),
            UnaryFn::Atan => x.atan(),
            UnaryFn::Abs => x.abs(),
            UnaryFn::Sign => {
                if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
        }
    }
}

impl BinaryFn {
    /// Evaluates the function at `(a, b)` in f64.
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            BinaryFn::Add => a + b,
            BinaryFn::Sub => a - b,
            BinaryFn::Mul => a * b,
            BinaryFn::Div => a / b,
            BinaryFn::Pow => pow(a, b),
            BinaryFn::RealPow => real_pow(a, b),
            BinaryFn::Atan2 => a.atan2(b),
        }
    }
}

/// `a^b` for a constant exponent `b`: exact repeated multiplication where
/// `b` is an integer, so that a negative base with an integer power is
/// defined (as it is in the shaders); otherwise [`real_pow`].
pub fn pow(a: f64, b: f64) -> f64 {
    if is_integer_exponent(b) {
        a.powi(b as i32)
    } else {
        real_pow(a, b)
    }
}

/// `a^b` for an exponent that is not a constant integer: NaN for a negative
/// base, whatever the exponent's value, as in the shaders (which decide
/// when they are compiled, not per value).
pub fn real_pow(a: f64, b: f64) -> f64 {
    if a < 0.0 {
        f64::NAN
    } else {
        a.powf(b)
    }
}

/// Whether `a^n` is an integer power: computed by repeated multiplication
/// on every target.
pub fn is_integer_exponent(n: f64) -> bool {
    n.fract() == 0.0 && n.abs() <= i32::MAX as f64
}

/// One node: a constant, a parameter, or a function of earlier nodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// The bits of an `f64` (never `-0.0`), so nodes can be hashed.
    Const(u64),
    /// One of the solid's parameters.
    Param(Param),
    /// A function of one earlier node.
    Unary(UnaryFn, NodeId),
    /// A function of two earlier nodes, in operand order.
    Binary(BinaryFn, NodeId, NodeId),
}

/// The arena of nodes with its intern table.
#[derive(Clone, Debug, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    interned: HashMap<Node, NodeId>,
    derivatives: HashMap<(NodeId, Param), NodeId>,
}

impl Graph {
    /// An empty graph.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of nodes in the arena.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the graph has no nodes.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node `id` stands for; `id` must come from this graph.
    pub fn node(&self, id: NodeId) -> Node {
        self.nodes[id.index()]
    }

    /// The value of a constant node.
    pub fn as_const(&self, id: NodeId) -> Option<f64> {
        match self.node(id) {
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    fn intern(&mut self, node: Node) -> NodeId {
        if let Some(&id) = self.interned.get(&node) {
            return id;
        }
        let id = NodeId(u32::try_from(self.nodes.len()).expect("graph exceeds u32 nodes"));
        self.nodes.push(node);
        self.interned.insert(node, id);
        id
    }

    /// The node of a constant, one per value: `-0.0` is `0.0`.
    pub fn constant(&mut self, value: f64) -> NodeId {
        // -0.0 and 0.0 are one node: nothing tpps computes tells them apart.
        let value = if value == 0.0 { 0.0 } else { value };
        self.intern(Node::Const(value.to_bits()))
    }

    /// The node of parameter `p`.
    pub fn param(&mut self, p: Param) -> NodeId {
        self.intern(Node::Param(p))
    }

    /// `a + b`, folded and simplified: zeros dropped, like terms collected
    /// (`u + u` is `2*u`), constants first and other operands ordered, so that
    /// `a + b` and `b + a` are one node.
    pub fn add(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.binary(BinaryFn::Add, a, b)
    }
    /// `a - b`, folded and simplified: `x - x` is 0, `x - c` is `-c + x`, like
    /// terms collected, and `c1 - (c2 - x)` is `(c1 - c2) + x`.
    pub fn sub(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.binary(BinaryFn::Sub, a, b)
    }
    /// `a * b`, folded and simplified: factors 0 and 1 absorbed, constant factors
    /// merged in front, like factors collected (`u*u` is `u^2`) and other operands
    /// ordered, so that `a*b` and `b*a` are one node.
    pub fn mul(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.binary(BinaryFn::Mul, a, b)
    }
    /// `a / b`, folded and simplified: `x/1` is `x`, `0/x` is 0, `x/x` is 1, and
    /// dividing by a constant is multiplying by its reciprocal.
    pub fn div(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.binary(BinaryFn::Div, a, b)
    }
    /// `-a`, folded and simplified: `-(-x)` is `x` and `-(x - y)` is `y - x`.
    pub fn neg(&mut self, a: NodeId) -> NodeId {
        self.unary(UnaryFn::Neg, a)
    }

    /// `1 - a`, the paper's ā.
    pub fn complement(&mut self, a: NodeId) -> NodeId {
        let one = self.constant(1.0);
        self.sub(one, a)
    }

    /// `f(a)`, folded where `a` is a constant; `-(-x)`, `-(x - y)`, `abs(abs(x))`
    /// and `abs(-x)` are simplified.
    pub fn unary(&mut self, f: UnaryFn, a: NodeId) -> NodeId {
        if let Some(x) = self.as_const(a) {
            return self.constant(f.apply(x));
        }
        match (f, self.node(a)) {
            (UnaryFn::Neg, Node::Unary(UnaryFn::Neg, x)) => x,
            (UnaryFn::Neg, Node::Binary(BinaryFn::Sub, x, y)) => self.sub(y, x),
            (UnaryFn::Abs, Node::Unary(UnaryFn::Abs | UnaryFn::Neg, x)) => self.unary(f, x),
            _ => self.intern(Node::Unary(f, a)),
        }
    }

    /// `f(a, b)`, folded where both are constants and simplified otherwise: the
    /// rules of [`Graph::add`], [`Graph::sub`], [`Graph::mul`] and [`Graph::div`],
    /// and for powers `x^0` and `1^x` are 1, `x^1` is `x`, and `(x^c)^d` is
    /// `x^(c*d)` where `c`, `d` and `c*d` are integers.
    pub fn binary(&mut self, f: BinaryFn, a: NodeId, b: NodeId) -> NodeId {
        let (ca, cb) = (self.as_const(a), self.as_const(b));
        if let (Some(x), Some(y)) = (ca, cb) {
            return self.constant(f.apply(x, y));
        }
        match f {
            BinaryFn::Add => self.simplify_add(a, b, ca, cb),
            BinaryFn::Sub => self.simplify_sub(a, b, ca, cb),
            BinaryFn::Mul => self.simplify_mul(a, b, ca, cb),
            BinaryFn::Div => {
                if cb == Some(1.0) || ca == Some(0.0) {
                    a
                } else if a == b {
                    self.constant(1.0)
                } else if let Some(y) = cb {
                    // Dividing by a constant is multiplying by its reciprocal,
                    // which lets constant factors merge.
                    let r = self.constant(1.0 / y);
                    self.mul(r, a)
                } else {
                    self.intern(Node::Binary(f, a, b))
                }
            }
            // A varying exponent: a real power, whatever it becomes.
            BinaryFn::Pow if cb.is_none() => self.binary(BinaryFn::RealPow, a, b),
            BinaryFn::RealPow if ca == Some(1.0) => self.constant(1.0),
            BinaryFn::RealPow => self.intern(Node::Binary(f, a, b)),
            BinaryFn::Pow => match (ca, cb) {
                (_, Some(0.0)) | (Some(1.0), _) => self.constant(1.0),
                (_, Some(1.0)) => a,
                _ => match self.node(a) {
                    // (x^c)^d = x^(c*d) holds for integer powers c, d and
                    // c*d.
                    Node::Binary(BinaryFn::Pow, x, c)
                        if cb.is_some_and(|d| {
                            self.as_const(c).is_some_and(|c| {
                                is_integer_exponent(c)
                                    && is_integer_exponent(d)
                                    && is_integer_exponent(c * d)
                            })
                        }) =>
                    {
                        let cd = self.mul(c, b);
                        self.binary(BinaryFn::Pow, x, cd)
                    }
                    _ => self.intern(Node::Binary(f, a, b)),
                },
            },
            BinaryFn::Atan2 => self.intern(Node::Binary(f, a, b)),
        }
    }

    fn simplify_add(&mut self, a: NodeId, b: NodeId, ca: Option<f64>, cb: Option<f64>) -> NodeId {
        if ca == Some(0.0) {
            return b;
        }
        if cb == Some(0.0) {
            return a;
        }
        // Constants go first, so that c1 + (c2 + x) folds to (c1 + c2) + x.
        if cb.is_some() {
            return self.add(b, a);
        }
        if ca.is_none() && cb.is_none() {
            if let Some(sum) = self.collect_terms(a, b, 1.0) {
                return sum;
            }
        }
        if let Node::Unary(UnaryFn::Neg, y) = self.node(b) {
            return self.sub(a, y);
        }
        if let Node::Unary(UnaryFn::Neg, x) = self.node(a) {
            return self.sub(b, x);
        }
        if let Some(c1) = ca {
            if let Some((c2, x, sign)) = self.const_plus(b) {
                let c = self.constant(c1 + c2);
                return if sign { self.add(c, x) } else { self.sub(c, x) };
            }
        }
        let (a, b) = if ca.is_none() && a > b {
            (b, a)
        } else {
            (a, b)
        };
        self.intern(Node::Binary(BinaryFn::Add, a, b))
    }

    fn simplify_sub(&mut self, a: NodeId, b: NodeId, ca: Option<f64>, cb: Option<f64>) -> NodeId {
        if cb == Some(0.0) {
            return a;
        }
        if ca == Some(0.0) {
            return self.neg(b);
        }
        if a == b {
            return self.constant(0.0);
        }
        if let Some(y) = cb {
            let c = self.constant(-y);
            return self.add(c, a);
        }
        if ca.is_none() {
            if let Some(difference) = self.collect_terms(a, b, -1.0) {
                return difference;
            }
        }
        if let Node::Unary(UnaryFn::Neg, y) = self.node(b) {
            return self.add(a, y);
        }
        if let Some(c1) = ca {
            // c1 - (c2 ± x): 1 - (1 - x) becomes x.
            if let Some((c2, x, sign)) = self.const_plus(b) {
                let c = self.constant(c1 - c2);
                return if sign { self.sub(c, x) } else { self.add(c, x) };
            }
        }
        self.intern(Node::Binary(BinaryFn::Sub, a, b))
    }

    /// A node as `c*x`: its constant factor (1 where it has none) and the
    /// rest.
    fn term(&self, id: NodeId) -> (f64, NodeId) {
        match self.node(id) {
            Node::Binary(BinaryFn::Mul, c, x) if self.as_const(c).is_some() => {
                (self.as_const(c).expect("matched"), x)
            }
            Node::Unary(UnaryFn::Neg, x) => (-1.0, x),
            _ => (1.0, id),
        }
    }

    /// `a + sign*b` with like terms collected, `c1*x ± c2*x = (c1 ± c2)*x`,
    /// where `b` is like `a` or like an operand of the sum or difference `a`
    /// (or, for a sum, the other way round): `u + u + … + u` is `n*u`, not a
    /// chain n deep. None when there is nothing to collect.
    fn collect_terms(&mut self, a: NodeId, b: NodeId, sign: f64) -> Option<NodeId> {
        let ((c1, x), (c2, y)) = (self.term(a), self.term(b));
        if x == y {
            let c = self.constant(c1 + sign * c2);
            return Some(self.mul(c, x));
        }
        let sides: &[(NodeId, NodeId)] = if sign > 0.0 {
            &[(a, b), (b, a)]
        } else {
            &[(a, b)]
        };
        for &(sum, other) in sides {
            let (f, p, q) = match self.node(sum) {
                Node::Binary(f @ (BinaryFn::Add | BinaryFn::Sub), p, q) => (f, p, q),
                _ => continue,
            };
            // The sign `other` enters with, relative to the operand it joins.
            let s = if sum == a { sign } else { 1.0 };
            let like = |g: &Graph, n: NodeId| g.term(n).1 == g.term(other).1;
            if like(self, p) {
                let merged = self.collect_terms(p, other, s)?;
                return Some(self.binary(f, merged, q));
            }
            if like(self, q) {
                let s = if f == BinaryFn::Sub { -s } else { s };
                let merged = self.collect_terms(q, other, s)?;
                return Some(self.binary(f, p, merged));
            }
        }
        None
    }

    /// A node as `x^n`: its base and constant integer exponent (1 where it
    /// is no such power).
    fn factor(&self, id: NodeId) -> (NodeId, f64) {
        match self.node(id) {
            Node::Binary(BinaryFn::Pow, x, n)
                if self.as_const(n).is_some_and(is_integer_exponent) =>
            {
                (x, self.as_const(n).expect("matched"))
            }
            _ => (id, 1.0),
        }
    }

    /// `a*b` with like factors collected, `x^m * x^n = x^(m+n)` for integer
    /// exponents, where `b` is like `a` or like a factor of the product `a`
    /// (or the other way round): `u*u*…*u` is `u^n`. None when there is
    /// nothing to collect.
    fn collect_factors(&mut self, a: NodeId, b: NodeId) -> Option<NodeId> {
        let ((x, m), (y, n)) = (self.factor(a), self.factor(b));
        if x == y && is_integer_exponent(m + n) {
            let mn = self.constant(m + n);
            return Some(self.binary(BinaryFn::Pow, x, mn));
        }
        for (product, other) in [(a, b), (b, a)] {
            let Node::Binary(BinaryFn::Mul, p, q) = self.node(product) else {
                continue;
            };
            let like = |g: &Graph, f: NodeId| g.factor(f).0 == g.factor(other).0;
            if like(self, p) {
                let merged = self.collect_factors(p, other)?;
                return Some(self.mul(merged, q));
            }
            if like(self, q) {
                let merged = self.collect_factors(q, other)?;
                return Some(self.mul(p, merged));
            }
        }
        None
    }

    /// Matches `c + x` (sign true) or `c - x` (sign false) with a constant c.
    fn const_plus(&self, id: NodeId) -> Option<(f64, NodeId, bool)> {
        match self.node(id) {
            Node::Binary(BinaryFn::Add, c, x) => self.as_const(c).map(|c| (c, x, true)),
            Node::Binary(BinaryFn::Sub, c, x) => self.as_const(c).map(|c| (c, x, false)),
            _ => None,
        }
    }

    fn simplify_mul(&mut self, a: NodeId, b: NodeId, ca: Option<f64>, cb: Option<f64>) -> NodeId {
        if cb.is_some() {
            return self.mul(b, a);
        }
        match ca {
            Some(0.0) => return a,
            Some(1.0) => return b,
            Some(-1.0) => return self.neg(b),
            Some(c1) => {
                if let Node::Binary(BinaryFn::Mul, c, x) = self.node(b) {
                    if let Some(c2) = self.as_const(c) {
                        let c = self.constant(c1 * c2);
                        return self.mul(c, x);
                    }
                }
                if let Node::Unary(UnaryFn::Neg, x) = self.node(b) {
                    let c = self.constant(-c1);
                    return self.mul(c, x);
                }
            }
            None => {}
        }
        if ca.is_none() {
            if let Some(product) = self.collect_factors(a, b) {
                return product;
            }
            // Pull a constant factor of either side to the front.
            for (x, y) in [(a, b), (b, a)] {
                if let Node::Binary(BinaryFn::Mul, c, z) = self.node(x) {
                    if self.as_const(c).is_some() {
                        let yz = self.mul(z, y);
                        return self.mul(c, yz);
                    }
                }
            }
        }
        let (a, b) = if ca.is_none() && a > b {
            (b, a)
        } else {
            (a, b)
        };
        self.intern(Node::Binary(BinaryFn::Mul, a, b))
    }

    /// Replaces parameter `p` by `value` everywhere under `root`, folding as
    /// it rebuilds (specialises a solid to one of its boundary faces).
    pub fn substitute(&mut self, roots: &[NodeId], p: Param, value: f64) -> Vec<NodeId> {
        let mut memo: HashMap<NodeId, NodeId> = HashMap::new();
        let order = self.reachable(roots);
        for id in order {
            let new = match self.node(id) {
                Node::Param(q) if q == p => self.constant(value),
                Node::Const(_) | Node::Param(_) => id,
                Node::Unary(f, a) => {
                    let a = memo[&a];
                    self.unary(f, a)
                }
                Node::Binary(f, a, b) => {
                    let (a, b) = (memo[&a], memo[&b]);
                    self.binary(f, a, b)
                }
            };
            memo.insert(id, new);
        }
        roots.iter().map(|r| memo[r]).collect()
    }

    /// Every node `roots` depend on, in arena (topological) order.
    pub fn reachable(&self, roots: &[NodeId]) -> Vec<NodeId> {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<NodeId> = roots.to_vec();
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut seen[id.index()], true) {
                continue;
            }
            match self.node(id) {
                Node::Unary(_, a) => stack.push(a),
                Node::Binary(_, a, b) => stack.extend([a, b]),
                Node::Const(_) | Node::Param(_) => {}
            }
        }
        (0..self.nodes.len())
            .filter(|&i| seen[i])
            .map(|i| NodeId(i as u32))
            .collect()
    }

    /// Whether `root` depends on parameter `p`.
    pub fn depends_on(&self, root: NodeId, p: Param) -> bool {
        self.reachable(&[root])
            .into_iter()
            .any(|id| self.node(id) == Node::Param(p))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A power with a varying exponent means on a face what it means in
    /// the solid: NaN for a negative base, though the face fixes the
    /// exponent (the GPU's face drew points the solid does not have).
    #[test]
    fn a_real_power_stays_real_where_its_exponent_is_fixed() {
        let mut g = Graph::new();
        let (u, v) = (g.param(Param::U), g.param(Param::V));
        let uu = g.binary(BinaryFn::Pow, u, u);
        let at = g.substitute(&[uu], Param::U, -1.0)[0];
        assert!(
            g.as_const(at).is_some_and(f64::is_nan),
            "(-1)^(-1) of a real power"
        );
        let vu = g.binary(BinaryFn::Pow, v, u);
        let face = g.substitute(&[vu], Param::U, 2.0)[0];
        assert!(matches!(
            g.node(face),
            Node::Binary(BinaryFn::RealPow, _, _)
        ));
        // Its derivative on the face: 2 v, so 0 at v = 0 (not 0 * inf).
        let d = g.derivative(vu, Param::V);
        let d_face = g.substitute(&[d], Param::U, 2.0)[0];
        let tape = crate::expr::eval::Tape::new(&g, &[face, d_face]);
        let [at_negative, at_zero] = [-0.5, 0.0].map(|v| tape.eval([0.0, v, 0.0]));
        assert!(at_negative[0].is_nan(), "v^2 of a real power at v < 0");
        assert_eq!(at_zero, vec![0.0, 0.0]);
        let two = g.constant(2.0);
        let square = g.binary(BinaryFn::Pow, v, two);
        assert!(matches!(g.node(square), Node::Binary(BinaryFn::Pow, _, _)));
    }

    #[test]
    fn simplification_rules() {
        let mut g = Graph::new();
        let u = g.param(Param::U);
        let zero = g.constant(0.0);
        let one = g.constant(1.0);
        assert_eq!(g.mul(u, zero), zero);
        assert_eq!(g.mul(u, one), u);
        assert_eq!(g.add(u, zero), u);
        let cu = g.complement(u);
        assert_eq!(g.complement(cu), u, "1-(1-x) = x");
        assert_eq!(g.binary(BinaryFn::Pow, u, one), u);
        assert_eq!(g.binary(BinaryFn::Pow, u, zero), one);
        let two = g.constant(2.0);
        let three = g.constant(3.0);
        let p = g.binary(BinaryFn::Pow, u, two);
        let p6 = g.binary(BinaryFn::Pow, p, three);
        let six = g.constant(6.0);
        assert_eq!(p6, g.binary(BinaryFn::Pow, u, six));
        assert_eq!(g.sub(u, u), zero);
        let nn = g.neg(u);
        assert_eq!(g.neg(nn), u);
    }

    #[test]
    fn hash_consing_merges_commuted_products() {
        let mut g = Graph::new();
        let u = g.param(Param::U);
        let v = g.param(Param::V);
        let two = g.constant(2.0);
        let a = g.mul(u, v);
        let b = g.mul(v, u);
        assert_eq!(a, b);
        let c = g.mul(two, a);
        let d = g.mul(v, two);
        let d = g.mul(u, d);
        assert_eq!(c, d);
    }

    #[test]
    fn like_terms_and_factors_collect() {
        let mut g = Graph::new();
        let u = g.param(Param::U);
        let mut sum = u;
        for _ in 1..200 {
            sum = g.add(sum, u);
        }
        let c = g.constant(200.0);
        assert_eq!(sum, g.mul(c, u), "u + … + u = 200*u");
        let uu = g.mul(u, u);
        let u3 = g.mul(uu, u);
        let three = g.constant(3.0);
        assert_eq!(u3, g.binary(BinaryFn::Pow, u, three), "u*u*u = u^3");
        let two = g.constant(2.0);
        let two_u = g.mul(two, u);
        let cu = g.complement(u);
        let s = g.add(cu, two_u);
        let one = g.constant(1.0);
        assert_eq!(s, g.add(one, u), "(1 - u) + 2u = 1 + u");
    }

    #[test]
    fn powers_past_i32_are_not_merged() {
        // (u^2)^(2e9) is 1 at u = -1; u^(4e9) would be a real power, NaN.
        let mut g = Graph::new();
        let u = g.param(Param::U);
        let two = g.constant(2.0);
        let big = g.constant(2e9);
        let square = g.binary(BinaryFn::Pow, u, two);
        let tower = g.binary(BinaryFn::Pow, square, big);
        assert_eq!(g.eval(tower, [-1.0, 0.0, 0.0]), 1.0);
        let huge = g.binary(BinaryFn::Pow, u, big);
        let product = g.mul(huge, huge);
        assert_eq!(g.eval(product, [-1.0, 0.0, 0.0]), 1.0);
    }

    #[test]
    fn a_power_with_a_varying_exponent_is_real() {
        // As in the shaders: NaN for a negative base, also where the
        // exponent happens to be an integer.
        let mut g = Graph::new();
        let (u, v) = (g.param(Param::U), g.param(Param::V));
        let half = g.constant(0.5);
        let base = g.sub(u, half);
        let two = g.constant(2.0);
        let exponent = g.mul(two, v);
        let p = g.binary(BinaryFn::Pow, base, exponent);
        assert!(g.eval(p, [0.0, 0.5, 0.0]).is_nan());
        assert_eq!(g.eval(p, [1.0, 0.5, 0.0]), 0.5);
    }

    #[test]
    fn substitution_folds() {
        let mut g = Graph::new();
        let u = g.param(Param::U);
        let v = g.param(Param::V);
        let uv = g.mul(u, v);
        let cu = g.complement(u);
        let e = g.add(uv, cu);
        let at0 = g.substitute(&[e], Param::U, 0.0)[0];
        assert_eq!(at0, g.constant(1.0));
        let at1 = g.substitute(&[e], Param::U, 1.0)[0];
        assert_eq!(at1, v);
    }
}
