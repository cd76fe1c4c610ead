cloud: [unclosed
image: {
