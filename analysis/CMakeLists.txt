# analysis layer — see issue 6
