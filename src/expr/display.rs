//! Infix text of a node, for diagnostics ("the coefficients sum to ...").

use super::{BinaryFn, Graph, Node, NodeId, UnaryFn};

/// Beyond this many characters the text is cut: a diagnostic shows a formula,
/// not a page of one.
const MAX_CHARS: usize = 200;

impl Graph {
    /// The node as infix text with only the parentheses it needs, cut after
    /// 200 characters.
    pub fn display(&self, id: NodeId) -> String {
        let mut s = String::new();
        self.write(id, 0, &mut s);
        if s.chars().count() > MAX_CHARS {
            s = s.chars().take(MAX_CHARS).collect::<String>() + "…";
        }
        s
    }

    /// Binding strength of a node's outermost operator (atoms bind tightest).
    fn precedence(&self, id: NodeId) -> u8 {
        match self.node(id) {
            Node::Const(bits) if f64::from_bits(bits) < 0.0 => 2,
            Node::Unary(UnaryFn::Neg, _) => 2,
            Node::Binary(BinaryFn::Add | BinaryFn::Sub, ..) => 1,
            Node::Binary(BinaryFn::Mul | BinaryFn::Div, ..) => 2,
            Node::Binary(BinaryFn::Pow | BinaryFn::RealPow, ..) => 3,
            _ => 9,
        }
    }

    /// Writes `id`, parenthesised when it binds looser than `outer` needs.
    fn write(&self, id: NodeId, outer: u8, out: &mut String) {
        if out.len() > MAX_CHARS * 4 {
            return;
        }
        let parens = self.precedence(id) < outer;
        if parens {
            out.push('(');
        }
        match self.node(id) {
            Node::Const(bits) => out.push_str(&f64::from_bits(bits).to_string()),
            Node::Param(p) => out.push_str(p.name()),
            Node::Unary(UnaryFn::Neg, a) => {
                out.push('-');
                self.write(a, 3, out);
            }
            Node::Unary(f, a) => {
                out.push_str(&format!("{f:?}").to_lowercase());
                out.push('(');
                self.write(a, 0, out);
                out.push(')');
            }
            Node::Binary(BinaryFn::Atan2, a, b) => {
                out.push_str("atan2(");
                self.write(a, 0, out);
                out.push_str(", ");
                self.write(b, 0, out);
                out.push(')');
            }
            Node::Binary(f, a, b) => {
                let (symbol, left, right) = match f {
                    BinaryFn::Add => (" + ", 1, 1),
                    BinaryFn::Sub => (" - ", 1, 2),
                    BinaryFn::Mul => ("*", 2, 2),
                    BinaryFn::Div => ("/", 2, 3),
                    _ => ("^", 4, 3),
                };
                self.write(a, left, out);
                out.push_str(symbol);
                self.write(b, right, out);
            }
        }
        if parens {
            out.push(')');
        }
    }
}
