//! Infix text of a node, for diagnostics ("the coefficients sum to ...").

use super::{BinaryFn, Graph, Node, NodeId, UnaryFn};

/// Beyond this many characters the text is cut: a diagnostic shows a formula,
/// not a page of one.
const MAX_CHARS: usize = 200;

impl Graph {
    pub fn display(&self, id: NodeId) -> String {
        let mut s = String::new();
        self.write(id, 0, &mut s);
        if s.chars().count() > MAX_CHARS {
            s = s.chars().take(MAX_CHARS).collect::<String>() + "…";
        }
        s
    }

    fn write(&self, id: NodeId, outer: u8, out: &mut String) {
        if out.len() > MAX_CHARS * 4 {
            return;
        }
        let (prec, text): (u8, Box<dyn Fn(&mut String)>) = match self.node(id) {
            Node::Const(bits) => {
                let c = f64::from_bits(bits);
                (if c < 0.0 { 2 } else { 9 }, Box::new(move |o| o.push_str(&format!("{c}"))))
            }
            Node::Param(p) => (9, Box::new(move |o| o.push_str(p.name()))),
            Node::Unary(UnaryFn::Neg, a) => (
                2,
                Box::new(move |o| {
                    o.push('-');
                    self.write(a, 3, o);
                }),
            ),
            Node::Unary(f, a) => (
                9,
                Box::new(move |o| {
                    o.push_str(&format!("{f:?}").to_lowercase());
                    o.push('(');
                    self.write(a, 0, o);
                    o.push(')');
                }),
            ),
            Node::Binary(BinaryFn::Atan2, a, b) => (
                9,
                Box::new(move |o| {
                    o.push_str("atan2(");
                    self.write(a, 0, o);
                    o.push_str(", ");
                    self.write(b, 0, o);
                    o.push(')');
                }),
            ),
            Node::Binary(f, a, b) => {
                let (prec, sym, left, right) = match f {
                    BinaryFn::Add => (1, " + ", 1, 1),
                    BinaryFn::Sub => (1, " - ", 1, 2),
                    BinaryFn::Mul => (2, "*", 2, 2),
                    BinaryFn::Div => (2, "/", 2, 3),
                    _ => (3, "^", 4, 3),
                };
                (
                    prec,
                    Box::new(move |o| {
                        self.write(a, left, o);
                        o.push_str(sym);
                        self.write(b, right, o);
                    }),
                )
            }
        };
        if prec < outer {
            out.push('(');
            text(out);
            out.push(')');
        } else {
            text(out);
        }
    }
}
