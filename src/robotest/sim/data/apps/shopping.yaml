# ShopNow: browse a catalogue, fill a cart, check out with an address form.
name: shopping
title: ShopNow
device_class: phone
icon: cart
state:
  cart: 0
  selected: 0
  fav: false
  address: ""
  express: false
  ordered: 0
start: home
templates:
  tabs: &tabs
    id: tabs
    kind: tabbar
    tabs:
      - {text: Home, icon: home, action: {handler: nav.home, lines: 2, goto: home, replace: true}}
      - {text: Cart, icon: cart, action: {handler: nav.cart, lines: 2, goto: cart, replace: true}}
      - {text: Orders, icon: bag, action: {handler: nav.orders, lines: 2, goto: orders, replace: true}}
      - {text: Profile, icon: user, action: {handler: nav.profile, lines: 2, goto: profile, replace: true}}
screens:
  - id: home
    title: Shop
    enter_lines: 6
    widgets:
      - {id: search, kind: icon, icon: search, box: [316, 54, 404, 100],
         action: {lines: 3, goto: search}}
      - {id: banner, kind: image, icon: star, height: 200}
      - {id: deals, kind: text, text: "Today's deals"}
      - id: products
        kind: list
        row_height: 128
        rows:
          - {text: Apples, subtitle: "$2 per kg", icon: food}
          - {text: Bread, subtitle: "$3", icon: food}
          - {text: Coffee beans, subtitle: "$12", icon: food}
          - {text: Headphones, subtitle: "$59", icon: music}
          - {text: Desk lamp, subtitle: "$24", icon: star}
          - {text: Notebook, subtitle: "$4", icon: note}
          - {text: Water bottle, subtitle: "$9", icon: star}
          - {text: Umbrella, subtitle: "$15", icon: star}
          - {text: Backpack, subtitle: "$45", icon: bag}
          - {text: Gift card, subtitle: "$25", icon: coin}
        row_action: {handler: home.openProduct, lines: 4, set: {selected: "item"}, goto: product}
      - *tabs
  - id: search
    title: Search
    back_button: true
    enter_lines: 4
    widgets:
      - {id: hint, kind: text, text: "Popular searches"}
      - id: popular
        kind: list
        rows: [Coffee, Headphones, Lamp, Backpack, Umbrella, Bread, Apples, Notebook]
        row_action: {handler: search.pick, lines: 3, guard: "item < 5", set: {selected: "item + 2"}, goto: product,
                     then_lines: 2, else: {lines: 2, set: {selected: 0}, goto: product}}
  - id: product
    title: Product
    back_button: true
    enter_lines: 5
    widgets:
      - {id: photo, kind: image, icon: bag, height: 300}
      - {id: name, kind: text, text: "Product #{selected}"}
      - {id: price, kind: text, text: "In stock - ships in 2 days"}
      - id: favourite
        kind: checkbox
        text: Favourite
        bind: fav
        action: {lines: 2, guard: "fav", then_lines: 2, else: {lines: 1}}
      - id: add
        kind: button
        text: Add to cart
        action: {lines: 4, guard: "cart < 3", set: {cart: "cart + 1"}, then_lines: 2, else: {lines: 3}}
      - {id: tocart, kind: button, text: Go to cart, action: {lines: 2, goto: cart}}
  - id: cart
    title: Cart
    enter_lines: 6
    widgets:
      - {id: summary, kind: text, text: "{cart} items in cart"}
      - {id: empty, kind: image, icon: cart, height: 180}
      - id: clear
        kind: button
        text: Clear cart
        action: {lines: 3, guard: "cart > 0", goto: confirm_clear, then_lines: 1, else: {lines: 2}}
      - id: checkout
        kind: button
        text: Checkout
        action: {lines: 5, guard: "cart > 0", goto: checkout, then_lines: 2, else: {lines: 2}}
      - *tabs
  - id: confirm_clear
    title: Empty the cart?
    modal: true
    enter_lines: 2
    widgets:
      - {id: warn, kind: text, text: "All items will be removed"}
      - {id: remove_all, kind: button, text: Remove all, action: {lines: 3, set: {cart: 0}, back: true}}
      - {id: keep, kind: button, text: Keep, action: {lines: 1, back: true}}
  - id: checkout
    title: Checkout
    back_button: true
    enter_lines: 7
    widgets:
      - {id: addr_label, kind: text, text: "Delivery address"}
      - {id: address, kind: input, text: "Street and city", bind: address, sample: "main st 5"}
      - id: express
        kind: switch
        text: Express delivery
        bind: express
        action: {lines: 2, guard: "express", then_lines: 2, else: {lines: 1}}
      - id: pay
        kind: button
        text: Place order
        action: {lines: 6, guard: "address != \"\"", set: {ordered: "ordered + 1", cart: 0}, goto: done,
                 then_lines: 4, else: {lines: 3}}
  - id: done
    title: Thank you
    enter_lines: 4
    widgets:
      - {id: ok_img, kind: image, icon: check, height: 240}
      - {id: msg, kind: text, text: "Order placed"}
      - {id: again, kind: button, text: Continue shopping, action: {lines: 2, goto: home, replace: true}}
  - id: orders
    title: Orders
    enter_lines: 5
    widgets:
      - {id: count, kind: text, text: "{ordered} orders"}
      - id: history
        kind: list
        rows: ["#1001 delivered", "#1002 delivered", "#1003 shipped", "#1004 packing", "#1005 cancelled",
               "#1006 delivered", "#1007 delivered", "#1008 returned", "#1009 shipped", "#1010 delivered",
               "#1011 delivered", "#1012 shipped"]
        row_action: {handler: orders.open, lines: 3, guard: "ordered > 0", goto: order_detail, then_lines: 2,
                     else: {lines: 2}}
      - *tabs
  - id: order_detail
    title: Order
    back_button: true
    enter_lines: 4
    widgets:
      - {id: status, kind: text, text: "Status: shipped"}
      - {id: track, kind: button, text: Track parcel, action: {lines: 3}}
      - {id: cancel, kind: button, text: Cancel order, action: {lines: 4, guard: "ordered > 1", then_lines: 2, else: {lines: 2}}}
  - id: profile
    title: Profile
    enter_lines: 4
    widgets:
      - {id: avatar, kind: image, icon: user, height: 200}
      - {id: username, kind: text, text: "Guest user"}
      - {id: signout, kind: button, text: Sign out, action: {lines: 3, set: {cart: 0, ordered: 0}, goto: home, replace: true}}
      - *tabs
crashes:
  - {id: crash_order_cancel, screen: order_detail, widget: cancel, when: "ordered == 1"}
  - {id: crash_express_no_address, screen: checkout, widget: express, when: "value and address == \"\""}
freezes:
  - {id: anr_track, screen: order_detail, widget: track, when: "true", seconds: 6.0, dialog: true}
