fn main() {
    let src = std::fs::read_to_string(std::env::args().nth(1).unwrap()).unwrap();
    match tpps::check_source(&src) {
        Ok(c) => {
            println!("{}", c.warnings.render("f", &src, false));
            let i = tpps::intersect::Intersector::new(&c.solid);
            println!("{:#?}", i.intersect([7.0, 5.0, 4.0], [0.0, 1.0, 2.0]));
        }
        Err(d) => println!("{}", d.render("f", &src, false)),
    }
}
