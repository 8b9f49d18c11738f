//! (skeleton: to be filled under issue 3)
