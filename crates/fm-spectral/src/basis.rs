//! (skeleton: to be filled under issues 2 and 3)
