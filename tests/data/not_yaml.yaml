name: [unclosed
duration_s: {
